// Reading and writing knowledge bases in FCL (IEC 61131-7 Fuzzy Control Language), as
// fuzzylite 6 and jFuzzyLogic write it.
//
// Read: FUNCTION_BLOCK, VAR_INPUT / VAR_OUTPUT, FUZZIFY / DEFUZZIFY with RANGE, TERM
// (point lists "(x, y) ...", singletons "value", and named shapes "Triangle a b c [h]",
// fuzzylite's and jFuzzyLogic's names), METHOD, ACCU, DEFAULT (a number, nan, NC, or
// "value | NC"), LOCK (RANGE, PREVIOUS), RULEBLOCK with AND / OR / ACT / ACCU and
// "RULE n : IF condition THEN variable IS term [, | AND ...] [WITH w];" where conditions
// combine "variable IS [hedges] term" with AND, OR, NOT and parentheses (NOT binds
// tightest, then AND, then OR). Keywords are case-insensitive; comments are // ..., (* *),
// /* */ and # .... Every error names the file, line and column and what was expected.
//
// Write: normalised FCL in fuzzylite's layout (which fuzzylite 6 reads back), with numbers
// in the shortest form that reads back exactly, so write(read(x)) read again is the same
// knowledge base.
#pragma once

#include <string>
#include <string_view>

#include "frameplan/fuzzy/knowledge_base.h"

namespace frameplan::fuzzy {

// Parses and validates; throws InputError. `file` names the source in messages.
KnowledgeBase read_fcl(std::string_view text, const std::string& file = "<fcl>");
KnowledgeBase read_fcl_file(const std::string& path);

std::string write_fcl(const KnowledgeBase& kb);

// One rule as FCL ("if x is very a and y is b then z is c with 0.5"), without "RULE n :".
std::string format_rule(const Rule& rule);

// Numbers as the writer prints them: the shortest text that reads back to the same double;
// "nan", "inf", "-inf".
std::string format_number(double value);

}  // namespace frameplan::fuzzy
