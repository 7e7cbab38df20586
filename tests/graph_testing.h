// Small helpers for tests that check what a compiled render graph keeps: the
// passes in execution order and each kept image's format, size and import
// and export states, read from the plan itself (not from its text dump), with
// gtest printers so a failed comparison names the image.
#pragma once
#include <gtest/gtest.h>

#include <optional>
#include <ostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "engine/graph/graph.h"

namespace shafts::test {

struct KeptImage {
  enum Import { NotImported, Imported, ImportedKept };
  std::string name;
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t width = 0, height = 0, depth = 1, layers = 1;
  bool output_relative = false;  // sized from the output (ImageExtent::relative)
  Import import = NotImported;   // ImportedKept: imported with its contents valid
  std::optional<Access> exported;
  bool operator==(const KeptImage&) const = default;
};

inline void PrintTo(const KeptImage& k, std::ostream* os) {
  *os << k.name << " " << format_name(k.format) << " " << k.width << "x" << k.height;
  if (k.depth > 1) *os << "x" << k.depth;
  if (k.layers > 1) *os << " [" << k.layers << " layers]";
  if (k.output_relative) *os << " (output-relative)";
  if (k.import != KeptImage::NotImported)
    *os << (k.import == KeptImage::ImportedKept ? " imported (kept)" : " imported");
  if (k.exported) *os << " exported as " << access_info(*k.exported).name;
}

struct KeptFrame {
  std::vector<std::string> passes;  // in execution order
  std::vector<KeptImage> images;    // in the plan's order (CompiledGraph::images)
};

inline KeptFrame kept_of(const Graph& g, const CompiledGraph& c) {
  KeptFrame k;
  for (const PlannedPass& pp : c.order) k.passes.push_back(g.passes()[pp.pass].name);
  for (const PhysicalImage& ph : c.images) {
    const ImageNode& img = g.images()[ph.image];
    KeptImage i;
    i.name = img.desc.name;
    i.format = img.desc.format;
    i.width = ph.width;
    i.height = ph.height;
    i.depth = ph.depth;
    i.layers = ph.layers;
    i.output_relative = img.desc.extent.kind == ImageExtent::Kind::OutputRelative;
    if (img.imported)
      i.import = img.import_state.contents_valid ? KeptImage::ImportedKept : KeptImage::Imported;
    i.exported = img.export_access;
    k.images.push_back(std::move(i));
  }
  return k;
}

// The nodes of a DOT dump (dump_dot: one `  ID [...]` or `  A -> B...` per
// line) that no edge touches, in the order they are declared.
inline std::vector<std::string> unconnected_dot_nodes(const std::string& dot) {
  std::vector<std::string> nodes;
  std::set<std::string> connected;
  std::istringstream lines(dot);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string first, second, third;
    words >> first >> second >> third;
    if (second == "->") {
      connected.insert(first);
      connected.insert(third.substr(0, third.find_first_of(";[")));
    } else if (second.rfind("[", 0) == 0 && first != "node") {
      nodes.push_back(first);
    }
  }
  std::vector<std::string> out;
  for (const std::string& n : nodes)
    if (!connected.count(n)) out.push_back(n);
  return out;
}

}  // namespace shafts::test
