// frameplan fuzzy eval | export: evaluate a knowledge base over a table of cases (the FLD
// layout fuzzylite uses), or write it back as normalised FCL.
#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "command.h"
#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/explanation.h"
#include "frameplan/fuzzy/fcl.h"
#include "frameplan/fuzzy/fll.h"

namespace frameplan::cli {
namespace {

struct FuzzyEvalOptions {
  std::string kb;
  std::string inputs = "-";
  bool exact = false;
  int resolution = 0;
  bool explain = false;
  std::string chaining;  // "", "activation" or "crisp"
};

struct FuzzyExportOptions {
  std::string kb;
  std::string to = "fcl";
  std::string chaining;
};

constexpr const char* kChainingHelp =
    "How a rule reading an output in its antecedent sees it: activation (fuzzylite's "
    "reading, the default: the term's activation degree in the output's fuzzy set so far, "
    "rules in order) or crisp (the term's membership at the output's defuzzified value, "
    "outputs in dependency order); given, it overrides the knowledge base's "
    "`// frameplan: chaining` line";

fuzzy::Chaining chaining_of(const std::string& name) {
  return name == "crisp" ? fuzzy::Chaining::kCrisp : fuzzy::Chaining::kActivation;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream in(line);
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

bool parse_number(const std::string& text, double& value) {
  if (text == "nan" || text == "NaN" || text == "-nan") {
    value = std::nan("");
    return true;
  }
  if (text == "inf" || text == "+inf" || text == "Inf") {
    value = INFINITY;
    return true;
  }
  if (text == "-inf" || text == "-Inf") {
    value = -INFINITY;
    return true;
  }
  const char* begin = text.data() + (!text.empty() && text[0] == '+' ? 1 : 0);
  const auto r = std::from_chars(begin, text.data() + text.size(), value);
  return r.ec == std::errc() && r.ptr == text.data() + text.size();
}

std::string fixed9(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.9f", v);
  return buffer;
}

// The table's cases, in the engine's input order. Reads everything before anything is
// printed, so a bad line leaves no half-written output.
std::vector<std::vector<double>> read_table(std::istream& in, const std::string& name,
                                            const fuzzy::Engine& engine,
                                            std::vector<int>& header_inputs) {
  std::string line;
  int number = 0;
  std::vector<int> column_input;  // per header column: input index, or -1 for an output
  bool have_header = false;
  std::vector<std::vector<double>> cases;
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> words = split(line);
    if (words.empty() || words[0][0] == '#') continue;
    if (!have_header) {
      have_header = true;
      bool outputs_started = false;
      std::vector<bool> seen(engine.input_count(), false);
      for (const std::string& w : words) {
        const int i = engine.input_index(w);
        if (i >= 0) {
          if (outputs_started)
            throw fuzzy::InputError(
                name, {number, 0},
                "header: input '" + w + "' after the outputs (inputs come first)");
          if (seen[i])
            throw fuzzy::InputError(name, {number, 0}, "header: input '" + w + "' named twice");
          seen[i] = true;
          column_input.push_back(i);
          header_inputs.push_back(i);
        } else if (engine.output_index(w) >= 0) {
          outputs_started = true;
          column_input.push_back(-1);
        } else {
          throw fuzzy::InputError(name, {number, 0},
                                  "header: '" + w + "' is not a variable of the knowledge base");
        }
      }
      for (std::size_t i = 0; i < seen.size(); ++i) {
        if (!seen[i])
          throw fuzzy::InputError(name, {number, 0},
                                  "header: input '" + engine.input_name(i) + "' is missing");
      }
      continue;
    }
    if (words.size() != column_input.size()) {
      throw fuzzy::InputError(name, {number, 0},
                              "expected " + std::to_string(column_input.size()) +
                                  " numbers (one per header column), found " +
                                  std::to_string(words.size()));
    }
    std::vector<double> row(engine.input_count());
    for (std::size_t c = 0; c < words.size(); ++c) {
      double v = 0;
      if (!parse_number(words[c], v))
        throw fuzzy::InputError(
            name, {number, 0},
            "column " + std::to_string(c + 1) + ": expected a number, found '" + words[c] + "'");
      if (column_input[c] < 0) continue;  // an expected output: ignored
      if (std::isnan(v))
        throw fuzzy::InputError(name, {number, 0},
                                "input '" + engine.input_name(column_input[c]) + "' is nan");
      row[column_input[c]] = v;
    }
    cases.push_back(std::move(row));
  }
  if (!have_header)
    throw fuzzy::InputError(name, {number + 1, 0}, "expected a header line of variable names");
  return cases;
}

int run_eval(const FuzzyEvalOptions& opt) {
  fuzzy::EngineSettings settings;
  if (opt.resolution > 0) {
    settings.mode = fuzzy::DefuzzificationMode::kSampled;
    settings.resolution = opt.resolution;
  }
  if (!opt.chaining.empty()) settings.chaining = chaining_of(opt.chaining);
  fuzzy::Engine engine = fuzzy::Engine::compile(fuzzy::read_knowledge_base_file(opt.kb), settings);
  std::vector<int> header_inputs;
  std::vector<std::vector<double>> cases;
  if (opt.inputs == "-") {
    cases = read_table(std::cin, "<stdin>", engine, header_inputs);
  } else {
    std::ifstream in(opt.inputs);
    if (!in) throw fuzzy::InputError(opt.inputs, {}, "cannot open the file");
    cases = read_table(in, opt.inputs, engine, header_inputs);
  }
  std::ostringstream out;
  for (int i : header_inputs) out << engine.input_name(i) << ' ';
  for (std::size_t o = 0; o < engine.output_count(); ++o)
    out << engine.output_name(o) << (o + 1 < engine.output_count() ? " " : "");
  out << '\n';
  std::vector<double> outputs(engine.output_count());
  for (const std::vector<double>& row : cases) {
    std::string explanation;
    if (opt.explain)
      explanation = engine.explain(row.data()).to_text();  // before evaluate: same state
    engine.evaluate(row.data(), outputs.data());
    for (int i : header_inputs) out << fixed9(row[i]) << ' ';
    for (std::size_t o = 0; o < outputs.size(); ++o)
      out << fixed9(outputs[o]) << (o + 1 < outputs.size() ? " " : "");
    out << '\n';
    if (opt.explain) out << explanation;
  }
  std::cout << out.str();
  return kExitOk;
}

int run_export(const FuzzyExportOptions& opt) {
  fuzzy::KnowledgeBase kb = fuzzy::read_knowledge_base_file(opt.kb);
  if (!opt.chaining.empty()) {
    kb.chaining = chaining_of(opt.chaining);
    kb.validate();  // crisp chaining: the cycle check
  }
  const std::string text = opt.to == "fll"   ? fuzzy::write_fll(kb)
                           : opt.to == "fis" ? fuzzy::write_fis(kb)
                                             : fuzzy::write_fcl(kb);
  std::cout << text;
  return kExitOk;
}

}  // namespace

void add_fuzzy_command(CLI::App& app, Action& action) {
  CLI::App* fuzzy =
      app.add_subcommand("fuzzy", "The Mamdani engine: evaluate or export an FCL knowledge base");
  fuzzy->require_subcommand(1);

  auto eval_opt = std::make_shared<FuzzyEvalOptions>();
  CLI::App* eval = fuzzy->add_subcommand(
      "eval",
      "Evaluate KB.fcl for each case of a table (FLD layout): a header line of variable names "
      "(the inputs, then optionally outputs, whose columns are ignored), then one line of "
      "space-separated numbers per case. Prints the inputs and then the outputs, 9 decimals, "
      "'nan' where no rule fired and the output has no DEFAULT. Inputs outside their range are "
      "clamped (see --explain); a nan input is an error.");
  eval->add_option("kb", eval_opt->kb,
                   "The knowledge base: FCL (IEC 61131-7, .fcl), fuzzylite's FLL (.fll) or MATLAB's FIS (.fis)")
      ->required();
  eval->add_option("--inputs", eval_opt->inputs,
                   "The table of cases, or - for standard input (default)");
  CLI::Option* exact = eval->add_flag(
      "--exact", eval_opt->exact,
      "Exact defuzzification (the default): closed-form integration over the "
      "breakpoints for piecewise-linear shapes, adaptive to 1e-9 of the range otherwise");
  CLI::Option* resolution =
      eval->add_option("--resolution", eval_opt->resolution,
                       "Sampled defuzzification at N samples, with fuzzylite's convention "
                       "(to compare with other tools)")
          ->check(CLI::PositiveNumber);
  exact->excludes(resolution);
  eval->add_flag(
      "--explain", eval_opt->explain,
      "After each case, print its explanation: memberships, rule strengths, the aggregated shape, "
      "the chosen term and runner-up with their margin");
  eval->add_option("--chaining", eval_opt->chaining, kChainingHelp)
      ->check(CLI::IsMember({"activation", "crisp"}));
  eval->callback([eval_opt, &action] { action = [eval_opt] { return run_eval(*eval_opt); }; });

  auto export_opt = std::make_shared<FuzzyExportOptions>();
  CLI::App* exp =
      fuzzy->add_subcommand("export", "Write KB.fcl back in normalised form to standard output");
  exp->add_option("kb", export_opt->kb, "The knowledge base (.fcl, fuzzylite's .fll or MATLAB's .fis)")->required();
  exp->add_option("--to", export_opt->to,
                  "Output format: fcl (the default), fll (fuzzylite) or fis (MATLAB; flat rules of input "
                  "terms only: what it cannot say is an error naming it)")
      ->check(CLI::IsMember({"fcl", "fll", "fis"}));
  exp->add_option("--chaining", export_opt->chaining,
                  "Write the knowledge base with this chaining (crisp adds the "
                  "`// frameplan: chaining crisp` line other tools ignore)")
      ->check(CLI::IsMember({"activation", "crisp"}));
  exp->callback(
      [export_opt, &action] { action = [export_opt] { return run_export(*export_opt); }; });
}

}  // namespace frameplan::cli
