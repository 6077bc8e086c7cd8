#include "frameplan/fuzzy/selector.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "frameplan/fuzzy/fcl.h"
#include "frameplan/fuzzy/fll.h"

namespace frameplan::fuzzy {

std::string knowledge_base_path(const std::string& dir, const std::string& subsystem) {
  std::vector<std::string> found;
  for (const char* ext : {".fcl", ".fll", ".fis"}) {
    const std::string file = dir + "/" + subsystem + ext;
    if (std::filesystem::exists(file)) found.push_back(file);
  }
  if (found.size() > 1) {
    throw InputError(found[0], {}, "two knowledge bases for " + subsystem + " (" + found[0] + ", " + found[1] +
                                       "): keep one");
  }
  return found.empty() ? dir + "/" + subsystem + ".fcl" : found.front();
}

Selector Selector::load(const std::string& dir, const std::vector<std::string>& subsystems,
                        const EngineSettings& settings) {
  Selector s;
  for (const std::string& name : subsystems) {
    const std::string file = knowledge_base_path(dir, name);
    const KnowledgeBase kb = read_knowledge_base_file(file);
    Engine engine = Engine::compile(kb, settings);
    const int output = engine.output_index(name);
    if (output < 0) {
      throw InputError(file, {},
                       "expected an output variable named \"" + name +
                           "\" (the subsystem), whose terms are its variant ids");
    }
    s.names_.push_back(name);
    s.entries_.push_back({file, std::move(engine), output});
  }
  return s;
}

Selector::Entry& Selector::entry(const std::string& subsystem) {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == subsystem) return entries_[i];
  }
  throw std::out_of_range("selector: no knowledge base loaded for " + subsystem);
}

const Selector::Entry& Selector::entry(const std::string& subsystem) const {
  return const_cast<Selector*>(this)->entry(subsystem);
}

std::vector<std::string> Selector::variants(const std::string& subsystem) const {
  const Entry& e = entry(subsystem);
  const auto output = static_cast<std::size_t>(e.output);
  std::vector<std::string> out(e.engine.term_count(output));
  for (std::size_t t = 0; t < out.size(); ++t) out[t] = e.engine.term_name(output, t);
  return out;
}

std::vector<std::string> Selector::facts_needed(const std::string& subsystem) const {
  const Engine& e = entry(subsystem).engine;
  std::vector<std::string> out;
  for (std::size_t i = 0; i < e.input_count(); ++i) out.push_back(e.input_name(i));
  return out;
}

SubsystemSelection Selector::select(const std::string& subsystem,
                                    const std::map<std::string, double>& facts, bool explain) {
  Entry& e = entry(subsystem);
  const KnowledgeBase& kb = e.engine.knowledge_base();
  std::vector<double> inputs(e.engine.input_count());
  std::string missing;
  SubsystemSelection out;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const std::string& name = e.engine.input_name(i);
    const auto it = facts.find(name);
    if (it == facts.end()) {
      missing += (missing.empty() ? "" : ", ") + name;
      continue;
    }
    if (std::isnan(it->second)) throw InputError(e.file, {}, "fact " + name + " is NaN");
    inputs[i] = it->second;
    const InputVariable* var = kb.find_input(name);
    if (var != nullptr && (it->second < var->minimum || it->second > var->maximum)) {
      out.clamped_facts.push_back(name);
    }
  }
  if (!missing.empty()) {
    throw InputError(e.file, {},
                     "the " + subsystem + " knowledge base needs facts not given: " + missing);
  }
  std::vector<double> outputs(e.engine.output_count());
  e.engine.evaluate(inputs.data(), outputs.data());
  out.subsystem = subsystem;
  out.file = e.file;
  out.crisp = outputs[static_cast<std::size_t>(e.output)];
  out.no_rule_fired = std::isnan(out.crisp);
  const std::size_t output = static_cast<std::size_t>(e.output);
  out.terms.resize(e.engine.term_count(output));
  out.memberships.assign(out.terms.size(), 0.0);
  for (std::size_t t = 0; t < out.terms.size(); ++t) out.terms[t] = e.engine.term_name(output, t);
  if (!out.no_rule_fired) e.engine.term_memberships(output, out.crisp, out.memberships.data());
  if (!out.no_rule_fired) {
    const TermChoice choice = e.engine.choose_term(static_cast<std::size_t>(e.output), out.crisp);
    if (choice.best >= 0) {
      out.variant = e.engine.term_name(static_cast<std::size_t>(e.output),
                                       static_cast<std::size_t>(choice.best));
    }
    if (choice.runner_up >= 0) {
      out.runner_up = e.engine.term_name(static_cast<std::size_t>(e.output),
                                         static_cast<std::size_t>(choice.runner_up));
    }
    out.margin = choice.margin;
  }
  if (explain) out.explanation = e.engine.explain(inputs.data());
  return out;
}

}  // namespace frameplan::fuzzy
