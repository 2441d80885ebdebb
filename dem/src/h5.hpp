#pragma once
// Small helpers over the HDF5 C++ API (private to bondlab::dem): whole 1D datasets and scalar
// attributes, with errors turned into exceptions that name the file and object.

#include <H5Cpp.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace bondlab::dem::h5 {

template <class T>
H5::PredType type_of();
template <>
inline H5::PredType type_of<double>() {
  return H5::PredType::NATIVE_DOUBLE;
}
template <>
inline H5::PredType type_of<std::int32_t>() {
  return H5::PredType::NATIVE_INT32;
}
template <>
inline H5::PredType type_of<std::int64_t>() {
  return H5::PredType::NATIVE_INT64;
}
template <>
inline H5::PredType type_of<std::uint8_t>() {
  return H5::PredType::NATIVE_UINT8;
}

template <class T>
void write(H5::Group& g, const std::string& name, const std::vector<T>& v, std::size_t columns = 1) {
  const hsize_t rows = columns == 1 ? v.size() : v.size() / columns;
  const hsize_t dims[2] = {rows, static_cast<hsize_t>(columns)};
  H5::DataSpace space(columns == 1 ? 1 : 2, dims);
  H5::DSetCreatPropList props;
  if (rows >= 4096 && columns == 1) {  // compress large arrays; small ones stay contiguous
    const hsize_t chunk[1] = {std::min<hsize_t>(rows, 65536)};
    props.setChunk(1, chunk);
    props.setDeflate(4);
  }
  auto ds = g.createDataSet(name, type_of<T>(), space, props);
  if (!v.empty()) ds.write(v.data(), type_of<T>());
}

template <class T>
std::vector<T> read(const H5::Group& g, const std::string& name) {
  if (!g.nameExists(name)) throw H5::Exception("read", "missing dataset '" + name + "'");
  auto ds = g.openDataSet(name);
  const auto space = ds.getSpace();
  hsize_t dims[2] = {0, 1};
  const int rank = space.getSimpleExtentNdims();
  if (rank < 1 || rank > 2) throw H5::Exception("read", "dataset '" + name + "' is not 1D or 2D");
  space.getSimpleExtentDims(dims);
  // A corrupted file can claim any extent: refuse what no bondlab file holds (1e7 discs at most, a
  // few values each) before allocating, instead of std::length_error or std::bad_alloc.
  constexpr hsize_t kMaxElements = 100'000'000;
  if (dims[0] > kMaxElements || (rank == 2 && dims[1] > kMaxElements / std::max<hsize_t>(dims[0], 1))) {
    throw H5::Exception("read", "dataset '" + name + "' has an impossible size");
  }
  std::vector<T> v(dims[0] * (rank == 2 ? dims[1] : 1));
  if (!v.empty()) ds.read(v.data(), type_of<T>());
  return v;
}

inline void attr(H5::H5Object& o, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, std::max<std::size_t>(value.size(), 1));
  auto a = o.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, value.empty() ? std::string(" ") : value);
}
inline void attr(H5::H5Object& o, const std::string& name, double value) {
  auto a = o.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_DOUBLE, &value);
}
inline void attr(H5::H5Object& o, const std::string& name, std::int64_t value) {
  auto a = o.createAttribute(name, H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_INT64, &value);
}

inline std::string read_string(const H5::H5Object& o, const std::string& name) {
  if (!o.attrExists(name)) throw H5::Exception("read", "missing attribute '" + name + "'");
  auto a = o.openAttribute(name);
  std::string value;
  a.read(a.getStrType(), value);
  return value;
}
inline double read_double(const H5::H5Object& o, const std::string& name) {
  if (!o.attrExists(name)) throw H5::Exception("read", "missing attribute '" + name + "'");
  double value = 0.0;
  o.openAttribute(name).read(H5::PredType::NATIVE_DOUBLE, &value);
  return value;
}
inline std::int64_t read_int(const H5::H5Object& o, const std::string& name) {
  if (!o.attrExists(name)) throw H5::Exception("read", "missing attribute '" + name + "'");
  std::int64_t value = 0;
  o.openAttribute(name).read(H5::PredType::NATIVE_INT64, &value);
  return value;
}

}  // namespace bondlab::dem::h5
