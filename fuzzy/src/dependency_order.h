// Internal: the order in which outputs are computed when rules chain (thesis F2).
#pragma once

#include <vector>

#include "frameplan/fuzzy/knowledge_base.h"

namespace frameplan::fuzzy::internal {

// Output indices in dependency order: an output comes after every output that a rule
// concluding on it uses in its antecedent. Throws InputError naming the variables of a
// cycle, at the first rule that closes it.
std::vector<int> output_order(const KnowledgeBase& kb);

}  // namespace frameplan::fuzzy::internal
