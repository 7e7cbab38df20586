// A verifier that replays a compiled plan and proves every access is covered
// by a barrier (DiligentCore's VERIFY idea: check states, change nothing).
// It is independent of the planner in engine/graph/graph.cpp: it models what a
// Vulkan barrier guarantees, not how the planner chose it, so a plan with a
// barrier missing or too narrow is caught on the CPU.
#pragma once
#include <string>
#include <vector>

#include "engine/graph/graph.h"

namespace shafts {

// Empty when every access is covered; otherwise one line per hazard, naming the
// pass, the image and what is missing. Also proves the memory plan: images
// that share bytes of a block (CompiledGraph::blocks) are never live at the
// same pass (lifetimes recomputed from the order), only transient images
// share, and each image that takes over another's bytes starts with a barrier
// from UNDEFINED ordered after every access of the image before it.
std::vector<std::string> verify_plan(const Graph& g, const CompiledGraph& c);

}  // namespace shafts
