// The report's page: its Markdown as HTML (markdown_to_html, report.h), for the subset the
// report writes: headings, paragraphs, tables, lists, code blocks, images and links.
#include <sstream>
#include <string>

#include "frameplan/validate/report.h"

namespace frameplan::validate {
namespace {

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Inline Markdown: ![alt](src), [text](href), **bold**, `code`; the rest escaped.
std::string inline_html(const std::string& s) {
  std::string out;
  std::size_t i = 0;
  while (i < s.size()) {
    const bool image = s.compare(i, 2, "![") == 0;
    if (image || s[i] == '[') {
      const std::size_t open = i + (image ? 2 : 1);
      const std::size_t mid = s.find("](", open);
      const std::size_t close = mid == std::string::npos ? mid : s.find(')', mid + 2);
      if (close != std::string::npos) {
        const std::string text = s.substr(open, mid - open);
        const std::string target = s.substr(mid + 2, close - mid - 2);
        if (image) {
          out += "<img src=\"" + html_escape(target) + "\" alt=\"" + html_escape(text) + "\">";
        } else {
          out += "<a href=\"" + html_escape(target) + "\">" + html_escape(text) + "</a>";
        }
        i = close + 1;
        continue;
      }
    }
    if (s.compare(i, 2, "**") == 0) {
      const std::size_t end = s.find("**", i + 2);
      if (end != std::string::npos) {
        out += "<strong>" + html_escape(s.substr(i + 2, end - i - 2)) + "</strong>";
        i = end + 2;
        continue;
      }
    }
    if (s[i] == '`') {
      const std::size_t end = s.find('`', i + 1);
      if (end != std::string::npos) {
        out += "<code>" + html_escape(s.substr(i + 1, end - i - 1)) + "</code>";
        i = end + 1;
        continue;
      }
    }
    out += html_escape(std::string(1, s[i]));
    ++i;
  }
  return out;
}

}  // namespace

std::string markdown_to_html(const std::string& md) {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>frameplan report"
          "</title>\n<style>body{font-family:sans-serif;max-width:90em;margin:2em auto;"
          "padding:0 1em}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid "
          "#bbb;padding:0.2em 0.5em;font-size:90%;vertical-align:top}th{background:#eee}"
          ".fail{background:#fdd}img{max-width:100%}td img{max-width:240px}</style>\n"
          "<script>\n"
          "window.addEventListener('load', function () {\n"
          "  var imgs = document.images, broken = [];\n"
          "  for (var i = 0; i < imgs.length; ++i) {\n"
          "    if (!imgs[i].complete || imgs[i].naturalWidth === 0) "
          "broken.push(imgs[i].getAttribute('src'));\n"
          "  }\n"
          "  document.body.setAttribute('data-images', String(imgs.length));\n"
          "  document.body.setAttribute('data-images-broken', String(broken.length));\n"
          "  document.body.setAttribute('data-broken-list', broken.join(' '));\n"
          "});\n"
          "</script>\n</head><body>\n";
  std::istringstream lines(md);
  std::string line;
  bool in_table = false, header_done = false, in_list = false;
  while (std::getline(lines, line)) {
    if (line.rfind("|", 0) == 0) {
      if (line.find("---") != std::string::npos && line.find_first_not_of("|-") == std::string::npos) {
        continue;
      }
      if (!in_table) {
        html << "<table>\n";
        in_table = true;
        header_done = false;
      }
      std::vector<std::string> cells;
      std::size_t pos = 1;
      while (pos < line.size()) {
        const std::size_t next = line.find('|', pos);
        if (next == std::string::npos) break;
        std::string c = line.substr(pos, next - pos);
        const auto a = c.find_first_not_of(' ');
        const auto b = c.find_last_not_of(' ');
        cells.push_back(a == std::string::npos ? "" : c.substr(a, b - a + 1));
        pos = next + 1;
      }
      const bool fail = line.find("**NO**") != std::string::npos ||
                        line.find("**does not hold**") != std::string::npos;
      html << (fail ? "<tr class=\"fail\">" : "<tr>");
      for (const std::string& c : cells) {
        html << (header_done ? "<td>" : "<th>") << inline_html(c)
             << (header_done ? "</td>" : "</th>");
      }
      html << "</tr>\n";
      header_done = true;
      continue;
    }
    if (in_table) {
      html << "</table>\n";
      in_table = false;
    }
    if (line.rfind("- ", 0) == 0) {
      if (!in_list) html << "<ul>\n";
      in_list = true;
      html << "<li>" << inline_html(line.substr(2)) << "</li>\n";
      continue;
    }
    if (in_list) {
      html << "</ul>\n";
      in_list = false;
    }
    if (line.rfind("# ", 0) == 0) {
      html << "<h1>" << inline_html(line.substr(2)) << "</h1>\n";
    } else if (line.rfind("## ", 0) == 0) {
      html << "<h2>" << inline_html(line.substr(3)) << "</h2>\n";
    } else if (line.rfind("### ", 0) == 0) {
      html << "<h3>" << inline_html(line.substr(4)) << "</h3>\n";
    } else if (!line.empty()) {
      html << "<p>" << inline_html(line) << "</p>\n";
    }
  }
  if (in_table) html << "</table>\n";
  if (in_list) html << "</ul>\n";
  html << "</body></html>\n";
  return html.str();
}

}  // namespace frameplan::validate
