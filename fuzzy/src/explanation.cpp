#include "frameplan/fuzzy/explanation.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

namespace frameplan::fuzzy {
namespace {

std::string fixed(double v, int decimals = 6) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

// JSON has no nan or inf: they are written as null.
nlohmann::json number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

}  // namespace

std::string Explanation::to_text() const {
  std::ostringstream out;
  out << "inputs:\n";
  for (const auto& in : inputs) {
    out << "  " << in.variable << " = " << fixed(in.value);
    if (in.clamped) out << " (outside the range: clamped to " << fixed(in.used_value) << ")";
    out << "\n   ";
    for (const auto& m : in.memberships) out << ' ' << m.term << '=' << fixed(m.degree, 4);
    out << '\n';
  }
  out << "rules:\n";
  for (const auto& r : rules) {
    out << "  " << (r.block.empty() ? "" : r.block + " ") << "RULE " << r.number << ": strength "
        << fixed(r.strength, 4) << " (antecedent " << fixed(r.antecedent, 4) << " x weight " << fixed(r.weight, 4)
        << ")  " << r.text << '\n';
  }
  out << "outputs:\n";
  for (const auto& o : outputs) {
    out << "  " << o.variable << " = " << fixed(o.value) << "  [" << o.method
        << (o.exact ? ", exact" : "") << "]";
    if (o.no_rule_fired) {
      out << "  no rule fired: "
          << (o.used_previous ? "kept the previous value" : (std::isnan(o.value) ? "no default" : "default value"));
    }
    out << "\n    activation:";
    for (const auto& a : o.activations) out << ' ' << a.term << '=' << fixed(a.degree, 4);
    out << '\n';
    if (!o.chosen.empty()) {
      out << "    chosen: " << o.chosen << " (membership " << fixed(o.chosen_membership, 4) << ")";
      if (!o.runner_up.empty())
        out << ", runner-up: " << o.runner_up << " (membership " << fixed(o.runner_up_membership, 4)
            << "), margin " << fixed(o.margin, 4);
      out << '\n';
    } else {
      out << "    chosen: none\n";
    }
    out << "    shape: " << o.shape.size() << " points";
    if (!o.shape.empty() && o.shape.size() <= 40) {
      out << ':';
      for (const auto& [x, y] : o.shape) out << " (" << fixed(x, 4) << ", " << fixed(y, 4) << ')';
    }
    out << '\n';
  }
  return out.str();
}

std::string Explanation::to_json() const {
  nlohmann::json j;
  j["inputs"] = nlohmann::json::array();
  for (const auto& in : inputs) {
    nlohmann::json m = nlohmann::json::object();
    for (const auto& t : in.memberships) m[t.term] = number(t.degree);
    j["inputs"].push_back({{"variable", in.variable},
                           {"value", number(in.value)},
                           {"used_value", number(in.used_value)},
                           {"clamped", in.clamped},
                           {"memberships", m}});
  }
  j["rules"] = nlohmann::json::array();
  for (const auto& r : rules) {
    j["rules"].push_back({{"block", r.block},
                          {"number", r.number},
                          {"text", r.text},
                          {"antecedent", number(r.antecedent)},
                          {"weight", number(r.weight)},
                          {"strength", number(r.strength)}});
  }
  j["outputs"] = nlohmann::json::array();
  for (const auto& o : outputs) {
    nlohmann::json a = nlohmann::json::object();
    for (const auto& t : o.activations) a[t.term] = number(t.degree);
    nlohmann::json shape = nlohmann::json::array();
    for (const auto& [x, y] : o.shape) shape.push_back({number(x), number(y)});
    j["outputs"].push_back({{"variable", o.variable},
                            {"value", number(o.value)},
                            {"no_rule_fired", o.no_rule_fired},
                            {"used_default", o.used_default},
                            {"used_previous", o.used_previous},
                            {"method", o.method},
                            {"exact", o.exact},
                            {"activations", a},
                            {"shape", shape},
                            {"chosen", o.chosen.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.chosen)},
                            {"runner_up", o.runner_up.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.runner_up)},
                            {"chosen_membership", number(o.chosen_membership)},
                            {"runner_up_membership", number(o.runner_up_membership)},
                            {"margin", number(o.margin)}});
  }
  return j.dump();
}

}  // namespace frameplan::fuzzy
