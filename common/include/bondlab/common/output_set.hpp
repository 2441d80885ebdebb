#pragma once
// A set of output files that belong together (law.toml + report.json + curves, or results.h5 +
// series.csv + summary.json) is committed as a whole: the files are written into a hidden staging
// directory inside the output directory, and only when every one of them was written completely
// are they renamed into place, followed by the completion marker. A killed or failed run leaves
// the staging directory (removed by the next run in that directory) and no marker, never a
// directory whose files look like a finished run.

#include <filesystem>
#include <string>
#include <vector>

namespace bondlab {

// Name of the marker a committed output set ends with; it lists the set's files.
inline constexpr const char* kCompletionMarker = ".bondlab-complete";

class OutputSet {
 public:
  // Creates `directory` if needed, removes this tool's stale temporaries and staging directories
  // left there by processes that no longer run, removes an earlier completion marker (the directory
  // is not complete while this run writes) and creates the staging directory. Throws InputError
  // naming `what` (the option that named the directory) when it cannot be created or written.
  explicit OutputSet(std::filesystem::path directory, const std::string& what = "--out");
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();  // removes the staging directory unless commit() succeeded

  // Where the set's files are written before commit().
  [[nodiscard]] const std::filesystem::path& staging() const noexcept { return staging_; }
  [[nodiscard]] const std::filesystem::path& directory() const noexcept { return directory_; }
  // Renames every file of the staging directory into the output directory, then writes the marker.
  // Throws std::runtime_error; returns the names of the files committed.
  std::vector<std::string> commit();

 private:
  std::filesystem::path directory_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

// For outputs that cannot be staged as one set (a campaign's run directories, written over hours
// and resumed): the marker is removed when such a run starts and written when it ended well.
void remove_completion_marker(const std::filesystem::path& directory);
void write_completion_marker(const std::filesystem::path& directory, const std::vector<std::string>& files);

// Removes, in `directory`, the temporaries of AtomicOutputFile (NAME.tmp.PID.N) and of render_png
// (NAME.tmp.PID.gp, .png, .log) and the staging directories of OutputSet (.partial.PID) whose process
// PID no longer runs. Never throws; returns
// how many entries it removed.
std::size_t remove_stale_temporaries(const std::filesystem::path& directory) noexcept;

// Throws InputError naming `what` (an option such as "--out") when `directory` does not
// exist or a file cannot be created in it, so that a long computation is not run for nothing.
void require_writable_directory(const std::filesystem::path& directory, const std::string& what);
// Creates `directory` (and its parents) and checks that it can be written; InputError naming `what`.
void create_output_directory(const std::filesystem::path& directory, const std::string& what);
// Checks, before a long computation, that `directory` can be written, or created where it does not
// exist yet, without creating anything (a run refused later for bad input leaves no trace);
// InputError naming `what`.
void check_output_directory(const std::filesystem::path& directory, const std::string& what);

}  // namespace bondlab
