#include "bondlab/common/html_report.hpp"

#include <sstream>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/common/svg_plot.hpp"

namespace bondlab::html {
namespace {

// One style sheet for every report: readable on screen, and on paper (A4, no backgrounds needed,
// a plot never split across pages, the sort hints hidden).
constexpr const char* kStyle = R"css(
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1200px; padding: 0 1em; color: #222; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; margin-top: 1.6em; }
.meta { color: #555; font-size: 0.9em; }
.verdict { border-left: 6px solid #1f77b4; background: #f3f7fb; padding: 0.6em 1em; font-size: 1.05em; }
.verdict.missing { border-left-color: #d62728; background: #fdf3f3; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.88em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.55em; text-align: right; vertical-align: top; }
th { background: #f0f0f0; text-align: left; } td.text { text-align: left; }
tr.flagged td, tr.selected td { font-weight: bold; } tr.selected td { background: #eef7ee; }
tr.fail td { background: #fdf0f0; } tr.pass td.verdict-cell { color: #2a7a2a; }
table.sortable th { cursor: pointer; } table.sortable th::after { content: " \2195"; color: #aaa; }
.swatch { display: inline-block; width: 0.9em; height: 0.9em; vertical-align: middle; border: 1px solid #888; }
.grid { display: grid; grid-template-columns: repeat(auto-fill, minmax(360px, 1fr)); gap: 0.8em; }
figure { margin: 0; break-inside: avoid; page-break-inside: avoid; } figcaption { font-size: 0.8em; color: #555; }
svg.plot { width: 100%; height: auto; background: #fff; }
svg.misfit-scale { width: 300px; height: 34px; }
svg.misfit-strip { width: 100%; height: auto; display: block; }
.bar { display: inline-block; height: 0.7em; background: #1f77b4; vertical-align: middle; }
.bar.final { background: #2ca02c; }
@media print {
  body { margin: 0; max-width: none; font-size: 10pt; }
  table.sortable th::after { content: ""; }
  .grid { grid-template-columns: repeat(2, 1fr); }
  h2 { break-after: avoid; page-break-after: avoid; }
  .verdict, tr.selected td, tr.fail td { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
}
)css";

// Sorting by a click on a header (numbers as numbers), and the mark that the script ran to its end.
constexpr const char* kScript = R"js(
(function () {
  function value(cell) {
    var t = cell.getAttribute('data-value') || cell.textContent.trim();
    var n = parseFloat(t.replace(/[^0-9eE+\-.]/g, ''));
    return isNaN(n) || /^[A-Za-z]/.test(t) ? t.toLowerCase() : n;
  }
  document.querySelectorAll('table.sortable').forEach(function (table) {
    table.querySelectorAll('th').forEach(function (th, column) {
      th.addEventListener('click', function () {
        var body = table.tBodies[0];
        var rows = Array.prototype.slice.call(body.rows);
        var up = th.getAttribute('data-order') !== 'up';
        th.setAttribute('data-order', up ? 'up' : 'down');
        rows.sort(function (a, b) {
          var x = value(a.cells[column]), y = value(b.cells[column]);
          var order = typeof x === typeof y ? (x < y ? -1 : x > y ? 1 : 0) : (typeof x === 'number' ? -1 : 1);
          return up ? order : -order;
        });
        rows.forEach(function (row) { body.appendChild(row); });
      });
    });
  });
  document.documentElement.setAttribute('data-ready', '1');
})();
)js";

}  // namespace

std::string render(const Table& table) {
  std::ostringstream out;
  out << "<table";
  if (!table.id.empty()) out << " id=\"" << svg::escape(table.id) << "\"";
  if (!table.css_class.empty()) out << " class=\"" << svg::escape(table.css_class) << "\"";
  out << "><thead><tr>";
  for (const auto& h : table.headers) out << "<th>" << svg::escape(h) << "</th>";
  out << "</tr></thead><tbody>";
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    out << "<tr";
    if (r < table.row_classes.size() && !table.row_classes[r].empty())
      out << " class=\"" << svg::escape(table.row_classes[r]) << "\"";
    out << ">";
    for (const auto& cell : table.rows[r]) {
      out << "<td";
      if (!cell.css_class.empty()) out << " class=\"" << svg::escape(cell.css_class) << "\"";
      out << ">" << (cell.markup ? cell.content : svg::escape(cell.content)) << "</td>";
    }
    out << "</tr>";
  }
  out << "</tbody></table>";
  return out.str();
}

std::string page(const std::string& title, const std::string& body) {
  std::ostringstream out;
  out << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
      << "<meta name=\"generator\" content=\"bondlab\"><title>" << svg::escape(title) << "</title><style>"
      << kStyle << "</style></head>\n<body>\n"
      << body << "\n<script>" << kScript << "</script>\n</body></html>\n";
  return out.str();
}

void write_page(const std::filesystem::path& path, const std::string& html) {
  write_file_atomically(path, [&](std::ostream& out) { out << html; });
}

void check_page_path(const std::filesystem::path& path, const std::string& option) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error))
    throw InputError({option, 0, 0}, path.string() + " is a directory; expected the name of a file to write");
  require_writable_directory(path.parent_path(), option);
}

}  // namespace bondlab::html
