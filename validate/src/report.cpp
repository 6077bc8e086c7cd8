#include "frameplan/validate/report.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace frameplan::validate {
namespace {

std::string ms(double v) {
  if (!std::isfinite(v)) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string fps(double frame_ms) {
  if (!std::isfinite(frame_ms) || frame_ms <= 0) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", 1000.0 / frame_ms);
  return buf;
}

std::string or_none(const std::string& s) { return s.empty() ? "(no rule fired)" : s; }
std::string or_nothing_fits(const std::string& s) { return s.empty() ? "(none within budget)" : s; }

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

void write_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::string tmp = path.string() + ".partial-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    out << text;
    if (!out.flush()) {
      std::filesystem::remove(tmp);
      throw std::runtime_error(path.string() + ": cannot write");
    }
  }
  std::filesystem::rename(tmp, path);
}

// Markdown tables to HTML, line by line: enough for the report's own output.
std::string markdown_to_html(const std::string& md) {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>frameplan validation"
          "</title>\n<style>body{font-family:sans-serif;max-width:80em;margin:2em auto}"
          "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:"
          "0.2em 0.5em;font-size:90%}th{background:#eee}.fail{background:#fdd}</style>"
          "</head><body>\n";
  std::istringstream lines(md);
  std::string line;
  bool in_table = false, header_done = false;
  while (std::getline(lines, line)) {
    if (line.rfind("|", 0) == 0) {
      if (line.find("---") != std::string::npos) continue;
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
        std::string cell = line.substr(pos, next - pos);
        const auto a = cell.find_first_not_of(' ');
        const auto b = cell.find_last_not_of(' ');
        cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
        pos = next + 1;
      }
      const bool fail = line.find("**NO**") != std::string::npos;
      html << (fail ? "<tr class=\"fail\">" : "<tr>");
      for (const std::string& c : cells) {
        html << (header_done ? "<td>" : "<th>") << html_escape(c)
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
    if (line.rfind("# ", 0) == 0) {
      html << "<h1>" << html_escape(line.substr(2)) << "</h1>\n";
    } else if (line.rfind("## ", 0) == 0) {
      html << "<h2>" << html_escape(line.substr(3)) << "</h2>\n";
    } else if (!line.empty()) {
      html << "<p>" << html_escape(line) << "</p>\n";
    }
  }
  if (in_table) html << "</table>\n";
  html << "</body></html>\n";
  return html.str();
}

}  // namespace

std::string report_markdown(const ReplayReport& report, const std::vector<RuleAnalysis>& rules,
                            const ReportContext& c) {
  std::ostringstream md;
  md << "# frameplan validation: the thesis's transition scenarios\n\n";
  md << "Machine: " << c.machine << ". Mode: " << c.mode
     << ". Models: " << (c.models_file.empty() ? "none" : c.models_file)
     << ". Revision: " << c.git_revision << ".\n\n";
  md << "Rule verification (thesis facts give the thesis's selection): " << report.verified
     << " of " << report.steps << " steps";
  if (report.failed > 0) md << ", " << report.failed << " FAILED";
  md << ". Selections with this machine's loads agree with the thesis: model "
     << report.model_agrees << ", real " << report.real_agrees << " of " << report.steps
     << " steps. Oscillations with hysteresis: " << report.oscillations << ".\n\n";
  md << "A rule can match the thesis and still be wrong on this machine: each step shows the "
        "selection from this machine's predicted (model) and measured (real) load beside the "
        "best quality that meets the frame budget. n/a: no model for that variant, or this "
        "build cannot render it.\n\n";
  for (const ScenarioResult& s : report.scenarios) {
    md << "## " << s.id << " (" << s.subsystem << ")\n\n";
    md << "| step | order | condition | thesis | with thesis facts | verified | model selection | "
          "model best fit | real selection | real best fit | alternatives: predicted ms / "
          "measured ms |\n";
    md << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const StepResult& r : s.steps) {
      std::string alts;
      for (const Alternative& a : r.alternatives) {
        alts += (alts.empty() ? "" : "; ") + a.variant + " " + ms(a.predicted_ms) + " / " +
                ms(a.measured_ms) + " (" + fps(a.measured_ms) + " FPS)";
      }
      md << "| " << r.claim << " | " << (r.reverse ? "reverse" : "forward") << " | " << r.condition
         << " | " << r.expected << " | " << or_none(r.thesis_selection) << " | "
         << (r.thesis_match ? "yes" : "**NO**") << " | "
         << (r.model.available ? or_none(r.model.selection) : "-") << " | "
         << (r.model.available ? or_nothing_fits(r.model.best_that_fits) : "-") << " | "
         << (r.real.available ? or_none(r.real.selection) : "-") << " | "
         << (r.real.available ? or_nothing_fits(r.real.best_that_fits) : "-") << " | " << alts
         << " |\n";
    }
    md << "\n";
  }
  if (c.crossovers != nullptr && !c.crossovers->variants.empty()) {
    const CrossoverTable& t = *c.crossovers;
    md << "## Crossovers on this machine\n\n";
    md << "Predicted FPS of each shadow algorithm by dynamic light count (" << c.crossover_scene
       << ", from the models). The thesis's thresholds: Chan & Durand up to 8 lights with "
          "near casters, shadow mapping from 3 to 13 with far casters, Chan & Durand from 14 "
          "(T4.2; C3-C6).\n\n";
    md << "| lights |";
    for (const std::string& v : t.variants) md << " " << v << " |";
    md << " fastest |\n|---|";
    for (std::size_t i = 0; i <= t.variants.size(); ++i) md << "---|";
    md << "\n";
    for (std::size_t l = 0; l < t.frame_ms.size(); ++l) {
      md << "| " << l + 1 << " |";
      std::size_t best = 0;
      for (std::size_t v = 0; v < t.variants.size(); ++v) {
        md << " " << fps(t.frame_ms[l][v]) << " |";
        if (t.frame_ms[l][v] < t.frame_ms[l][best]) best = v;
      }
      md << " " << t.variants[best] << " |\n";
    }
    md << "\n";
    if (t.crossovers.empty()) {
      md << "No crossover between 1 and " << t.frame_ms.size()
         << " lights: the order of the algorithms does not change with the light count "
            "here.\n\n";
    } else {
      for (const Crossover& x : t.crossovers) {
        md << "- " << x.faster_after << " overtakes " << x.slower_before << " at " << x.lights
           << " lights.\n";
      }
      md << "\n";
    }
  }
  if (!rules.empty()) {
    md << "## Rule-base analysis\n\n";
    md << "Each knowledge base evaluated over a grid of its input space: where no rule fires "
          "(gaps), where rules with different conclusions fire about equally (conflicts), and "
          "where more demand (lights, objects, particles, load) raises the selected quality "
          "(monotonicity).\n\n";
    md << "| knowledge base | grid points | gaps | conflicts | monotonicity "
          "|\n|---|---|---|---|---|\n";
    for (const RuleAnalysis& a : rules) {
      char share[32];
      std::snprintf(share, sizeof share, "%.1f%%", a.points ? 100.0 * a.gaps / a.points : 0.0);
      md << "| " << a.subsystem << " | " << a.points << " | " << a.gaps << " (" << share << ") | "
         << a.conflicts << " | " << a.monotonicity << " |\n";
    }
    md << "\n| knowledge base | finding | facts | detail |\n|---|---|---|---|\n";
    for (const RuleAnalysis& a : rules) {
      for (const RuleFinding& f : a.examples) {
        md << "| " << a.subsystem << " | " << f.kind << " | " << f.where << " | " << f.detail
           << " |\n";
      }
    }
    md << "\n";
  }
  return md.str();
}

void write_report(const ReplayReport& report, const std::vector<RuleAnalysis>& rules,
                  const ReportContext& context, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the report folder: " + ec.message());
  const std::string md = report_markdown(report, rules, context);
  write_atomically(std::filesystem::path(dir) / "report.md", md);
  write_atomically(std::filesystem::path(dir) / "index.html", markdown_to_html(md));
}

}  // namespace frameplan::validate
