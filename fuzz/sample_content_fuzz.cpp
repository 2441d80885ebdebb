// libFuzzer target: the sample reader on well-formed, sealed HDF5 files whose *content* is hostile.
//
// sample_file_fuzz feeds raw bytes, which the integrity seal now refuses before libhdf5 parses
// them; what stays reachable is bondlab's own reading of a file that libhdf5 parses correctly but
// that holds anything: missing or extra datasets and attributes, arrays of other lengths, ranks or
// element types, NaN, infinities, denormals, integers out of range, absurd extents, any text as the
// configuration. This target starts from the seed sample (fuzz/corpus/sample_file/tiny_60_discs.h5),
// applies the edits the fuzzer's bytes describe, writes the result with libhdf5, seals it as bondlab
// does, and reads it back. Only InputError may come out; an accepted sample must have passed
// validation.
#include <fuzzer/FuzzedDataProvider.h>

#include <bit>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "bondlab/common/input_error.hpp"
#include "bondlab/dem/sample_file.hpp"
#include "bondlab/dem/validate.hpp"
#include "h5_seal.hpp"
#include "scratch_file.hpp"

namespace {

enum class Element { f64, f32, i64, i32, u8 };

struct Dataset {
  Element element = Element::f64;
  std::vector<double> values;
  std::size_t columns = 1;   // 1: a 1D dataset; more: rank 2; 0: rank 3 (never valid)
  hsize_t claimed_rows = 0;  // > 0: a chunked dataset with this extent and nothing written
};
using Attribute = std::variant<double, std::int64_t, std::string>;

struct Group {
  std::map<std::string, Attribute> attributes;
  std::map<std::string, Dataset> datasets;
};
struct SampleFile {
  Group root, state;
};

Element element_of(const H5::DataType& type) {
  const auto size = type.getSize();
  if (type.getClass() == H5T_FLOAT) return size == 4 ? Element::f32 : Element::f64;
  if (size == 1) return Element::u8;
  return size == 4 ? Element::i32 : Element::i64;
}

H5::PredType h5_type(Element e) {
  switch (e) {
    case Element::f32: return H5::PredType::NATIVE_FLOAT;
    case Element::i64: return H5::PredType::NATIVE_INT64;
    case Element::i32: return H5::PredType::NATIVE_INT32;
    case Element::u8: return H5::PredType::NATIVE_UINT8;
    case Element::f64: break;
  }
  return H5::PredType::NATIVE_DOUBLE;
}

void read_attributes(const H5::H5Object& object, Group& group) {
  for (int k = 0; k < object.getNumAttrs(); ++k) {
    const auto a = object.openAttribute(static_cast<unsigned>(k));
    if (a.getTypeClass() == H5T_STRING) {
      std::string text;
      a.read(a.getStrType(), text);
      group.attributes[a.getName()] = text;
    } else if (a.getTypeClass() == H5T_INTEGER) {
      std::int64_t v = 0;
      a.read(H5::PredType::NATIVE_INT64, &v);
      group.attributes[a.getName()] = v;
    } else {
      double v = 0.0;
      a.read(H5::PredType::NATIVE_DOUBLE, &v);
      group.attributes[a.getName()] = v;
    }
  }
}

SampleFile load_seed() {
  SampleFile s;
  const H5::H5File file(BONDLAB_FUZZ_SEED_SAMPLE, H5F_ACC_RDONLY);
  read_attributes(file.openGroup("/"), s.root);
  const auto state = file.openGroup("state");
  read_attributes(state, s.state);
  for (hsize_t k = 0; k < state.getNumObjs(); ++k) {
    const std::string name = state.getObjnameByIdx(k);
    const auto ds = state.openDataSet(name);
    hsize_t rows = 0;
    ds.getSpace().getSimpleExtentDims(&rows);
    Dataset d;
    d.element = element_of(ds.getDataType());
    d.values.resize(rows);
    if (rows > 0) ds.read(d.values.data(), H5::PredType::NATIVE_DOUBLE);
    s.state.datasets[name] = std::move(d);
  }
  return s;
}

double any_double(FuzzedDataProvider& in, double original) {
  switch (in.ConsumeIntegralInRange<int>(0, 5)) {
    case 0: return std::bit_cast<double>(in.ConsumeIntegral<std::uint64_t>());  // NaN payloads too
    case 1: return original * in.ConsumeFloatingPointInRange<double>(-1e3, 1e3);
    case 2: return original + in.ConsumeFloatingPointInRange<double>(-1e-2, 1e-2);
    case 3:
      return in.PickValueInArray(
          {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
           -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::denorm_min(),
           std::numeric_limits<double>::max(), -0.0, 0.0, 1e308, -1e308});
    case 4: return static_cast<double>(in.ConsumeIntegral<std::int32_t>());
    default: return in.ConsumeFloatingPoint<double>();
  }
}

template <class Map>
typename Map::iterator pick(FuzzedDataProvider& in, Map& map) {
  auto it = map.begin();
  if (map.empty()) return it;
  std::advance(it, in.ConsumeIntegralInRange<std::size_t>(0, map.size() - 1));
  return it;
}

void edit_dataset(FuzzedDataProvider& in, Dataset& d) {
  switch (in.ConsumeIntegralInRange<int>(0, 5)) {
    case 0:  // one element, or a run of them
    case 1: {
      if (d.values.empty()) break;
      const auto first = in.ConsumeIntegralInRange<std::size_t>(0, d.values.size() - 1);
      const auto count = in.ConsumeIntegralInRange<std::size_t>(1, d.values.size() - first);
      const double value = any_double(in, d.values[first]);
      for (std::size_t k = first; k < first + count; ++k) d.values[k] = value;
      break;
    }
    case 2: d.values.resize(in.ConsumeIntegralInRange<std::size_t>(0, 2 * d.values.size() + 2)); break;
    case 3:
      d.element = in.PickValueInArray({Element::f64, Element::f32, Element::i64, Element::i32, Element::u8});
      break;
    case 4: d.columns = in.ConsumeIntegralInRange<std::size_t>(0, 3); break;
    default:  // extents no bondlab file has, stored lazily so that the file stays small
      d.claimed_rows = in.PickValueInArray<hsize_t>({100'000'001ULL, 1ULL << 40, 1ULL << 62});
      break;
  }
}

void edit_attribute(FuzzedDataProvider& in, Attribute& a) {
  switch (in.ConsumeIntegralInRange<int>(0, 3)) {
    case 0: {
      const double original = std::holds_alternative<double>(a) ? std::get<double>(a) : 1.0;
      a = any_double(in, original);
      break;
    }
    case 1: a = in.ConsumeIntegral<std::int64_t>(); break;
    case 2: a = in.ConsumeRandomLengthString(256); break;
    default:  // a configuration line appended to (or a text attribute grown by) fuzzed text
      if (std::holds_alternative<std::string>(a))
        std::get<std::string>(a) += "\n" + in.ConsumeRandomLengthString(128);
      break;
  }
}

void apply_edits(FuzzedDataProvider& in, SampleFile& s) {
  const int edits = in.ConsumeIntegralInRange<int>(1, 8);
  for (int e = 0; e < edits && in.remaining_bytes() > 0; ++e) {
    Group& group = in.ConsumeBool() ? s.state : s.root;
    switch (in.ConsumeIntegralInRange<int>(0, 4)) {
      case 0:
        if (auto it = pick(in, group.datasets); it != group.datasets.end()) edit_dataset(in, it->second);
        break;
      case 1:
        if (auto it = pick(in, group.datasets); it != group.datasets.end()) group.datasets.erase(it);
        break;
      case 2:
        if (auto it = pick(in, group.attributes); it != group.attributes.end())
          edit_attribute(in, it->second);
        break;
      case 3:
        if (auto it = pick(in, group.attributes); it != group.attributes.end()) group.attributes.erase(it);
        break;
      default:  // a dataset under another name, or where it does not belong
        if (auto it = pick(in, s.state.datasets); it != s.state.datasets.end())
          group.datasets[in.ConsumeBool() ? it->first : in.ConsumeRandomLengthString(16)] = it->second;
        break;
    }
  }
}

void write_attributes(H5::H5Object& object, const Group& group) {
  for (const auto& [name, value] : group.attributes) {
    if (name.empty()) continue;
    if (const auto* text = std::get_if<std::string>(&value)) {
      H5::StrType type(H5::PredType::C_S1, std::max<std::size_t>(text->size(), 1));
      object.createAttribute(name, type, H5::DataSpace(H5S_SCALAR))
          .write(type, text->empty() ? std::string(" ") : *text);
    } else if (const auto* integer = std::get_if<std::int64_t>(&value)) {
      object.createAttribute(name, H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR))
          .write(H5::PredType::NATIVE_INT64, integer);
    } else {
      object.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR))
          .write(H5::PredType::NATIVE_DOUBLE, &std::get<double>(value));
    }
  }
}

void write_datasets(H5::Group& g, const Group& group) {
  for (const auto& [name, d] : group.datasets) {
    if (name.empty() || name.find('/') != std::string::npos || name == ".") continue;
    if (d.claimed_rows > 0) {
      const hsize_t dims[1] = {d.claimed_rows}, chunk[1] = {1024};
      H5::DSetCreatPropList props;
      props.setChunk(1, chunk);
      g.createDataSet(name, h5_type(d.element), H5::DataSpace(1, dims), props);
      continue;
    }
    const std::size_t columns = d.columns == 0 ? 1 : d.columns;
    const hsize_t dims[3] = {d.values.size() / columns, columns, 1};
    const int rank = d.columns == 0 ? 3 : (d.columns == 1 ? 1 : 2);
    auto ds = g.createDataSet(name, h5_type(d.element), H5::DataSpace(rank, dims));
    if (dims[0] * columns > 0) ds.write(d.values.data(), H5::PredType::NATIVE_DOUBLE);  // HDF5 converts
  }
}

void write_file(const std::filesystem::path& path, const SampleFile& s) {
  {
    H5::H5File file(path.string(), H5F_ACC_TRUNC, bondlab::dem::h5::sealed_file_properties());
    auto root = file.openGroup("/");
    write_attributes(root, s.root);
    write_datasets(root, s.root);
    auto state = file.createGroup("state");
    write_attributes(state, s.state);
    write_datasets(state, s.state);
  }
  bondlab::dem::h5::seal(path);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const SampleFile seed = [] {
    H5::Exception::dontPrint();
    return load_seed();
  }();
  static const bondlab::fuzz::ScratchFile scratch("bondlab_fuzz_content", ".h5");
  const std::filesystem::path& file = scratch.path();
  FuzzedDataProvider in(data, size);
  SampleFile edited = seed;
  apply_edits(in, edited);
  try {
    write_file(file, edited);
  } catch (const H5::Exception&) {
    return 0;  // libhdf5 refused to write this combination (e.g. a name it does not accept): no case
  }
  try {
    const auto sample = bondlab::dem::read_sample(file);
    bondlab::dem::validate_loaded_state(sample.state, sample.config, file.string());
  } catch (const bondlab::InputError&) {
  }
  return 0;
}
