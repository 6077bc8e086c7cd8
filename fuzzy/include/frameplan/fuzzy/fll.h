// fuzzylite's FLL (the FuzzyLite Language) and MATLAB's FIS, read into and written from
// the same KnowledgeBase as FCL, so a knowledge base from either tool loads unchanged.
//
// FLL: "Engine:", "InputVariable:", "OutputVariable:" and "RuleBlock:" sections of
// "key: value" lines ('#' starts a comment): range, lock-range, term (name, fuzzylite's
// class name, its parameters and an optional height), aggregation, defuzzifier (its
// resolution or type is read and ignored: our defuzzifiers are exact), default,
// lock-previous, conjunction, disjunction, implication, activation (General, First N T,
// Last N T, Highest N, Lowest N, Proportional, Threshold OP T) and "rule:" lines in
// fuzzylite's rule language. "none" for a norm is the default (aggregation none is the
// unbounded sum, as fuzzylite adds activations without one). Output terms "Constant v"
// are singletons (for WeightedAverage / WeightedSum). Errors name the file, line and
// column.
//
// FIS: [System], [InputN], [OutputN], [Rules] as MATLAB's Fuzzy Logic Toolbox writes
// them (Type 'mamdani'): AndMethod, OrMethod, ImpMethod, AggMethod (min, prod, max,
// probor, sum), DefuzzMethod (centroid, bisector, mom, som, lom), MFn='name':'type',[p ...]
// for trimf, trapmf, gaussmf, gauss2mf, gbellmf, sigmf, dsigmf, psigmf, pimf, smf, zmf,
// and rules "i1 i2 ..., o1 ... (w) : c" (0 for no condition, negative for NOT, c 1 for
// AND and 2 for OR).
#pragma once

#include <string>
#include <string_view>

#include "frameplan/fuzzy/knowledge_base.h"

namespace frameplan::fuzzy {

// Parse and validate; throw InputError naming the file, line and column.
KnowledgeBase read_fll(std::string_view text, const std::string& file = "<fll>");
KnowledgeBase read_fis(std::string_view text, const std::string& file = "<fis>");

// Throw InputError for what the format cannot say (FLL: NOT of a compound condition, a
// crisp-chaining knowledge base; FIS: any rule that is not a flat AND or OR of input terms,
// hedges other than NOT, chaining, several rule blocks, shapes MATLAB lacks).
std::string write_fll(const KnowledgeBase& kb);
std::string write_fis(const KnowledgeBase& kb);

// By extension: .fcl, .fll or .fis (InputError for another).
KnowledgeBase read_knowledge_base_file(const std::string& path);

}  // namespace frameplan::fuzzy
