#pragma once
// The frame of bondlab's HTML reports: one self-contained page (inline CSS, inline SVG from
// svg_plot.hpp, a few lines of inline JavaScript), nothing fetched from the network, laid out for
// the screen and for print. Tables are built cell by cell; the page is written atomically.

#include <filesystem>
#include <string>
#include <vector>

namespace bondlab::html {

// A table cell: text (escaped when the table is rendered) or markup taken as it is.
struct Cell {
  std::string content;
  bool markup = false;
  std::string css_class;
};
[[nodiscard]] inline Cell text(std::string content, std::string css_class = {}) {
  return {std::move(content), false, std::move(css_class)};
}
[[nodiscard]] inline Cell markup(std::string content, std::string css_class = {}) {
  return {std::move(content), true, std::move(css_class)};
}

struct Table {
  std::string id;         // element id (empty: none)
  std::string css_class;  // e.g. "sortable": the page's script sorts it by a click on a header
  std::vector<std::string> headers;
  std::vector<std::vector<Cell>> rows;
  std::vector<std::string> row_classes;  // per row (may be shorter than rows)
};
[[nodiscard]] std::string render(const Table& table);

// The whole page: <!doctype html>, title, the shared style sheet and `body`. The page's script
// makes tables of class "sortable" sortable and, once it has run to its end, marks the document
// element with data-ready="1" (a page whose script failed has no such mark).
[[nodiscard]] std::string page(const std::string& title, const std::string& body);

// Writes `html` to `path` atomically (common/atomic_file.hpp): a failed write leaves no file.
void write_page(const std::filesystem::path& path, const std::string& html);

// Throws InputError naming `option` (e.g. "--html") when `path` is a directory, or the directory
// that is to hold it does not exist or cannot be written, so that a long computation is not run
// for nothing. (Any single output file may be checked so, not only a page.)
void check_page_path(const std::filesystem::path& path, const std::string& option);

}  // namespace bondlab::html
