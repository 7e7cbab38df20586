// Printing is a compile phase of its own: a stable text dump that reads like
// a report (and serves as a golden file), and Graphviz DOT with culled passes
// greyed out. Nothing here depends on pointer values or hash order.
#include <cstdio>
#include <set>
#include <sstream>

#include "engine/graph/graph.h"

namespace shafts {
namespace {

const char* pass_type_name(PassType t) {
  switch (t) {
    case PassType::Compute:
      return "compute";
    case PassType::Graphics:
      return "graphics";
    case PassType::Transfer:
      return "transfer";
  }
  return "?";
}

std::string extent_text(const ImageDesc& d, const PhysicalImage* ph) {
  std::ostringstream o;
  if (ph) {
    o << ph->width << "x" << ph->height;
    if (d.type == VK_IMAGE_TYPE_3D) o << "x" << ph->depth;
  } else if (d.extent.kind == ImageExtent::Kind::Absolute) {
    o << d.extent.width << "x" << d.extent.height;
    if (d.type == VK_IMAGE_TYPE_3D) o << "x" << d.extent.depth;
  }
  if (d.extent.kind == ImageExtent::Kind::OutputRelative)
    o << " (output x" << d.extent.scale_x << (d.extent.scale_x == d.extent.scale_y ? "" : ",")
      << (d.extent.scale_x == d.extent.scale_y ? "" : std::to_string(d.extent.scale_y)) << ")";
  if (d.layers > 1) o << " [" << d.layers << " layers]";
  return o.str();
}

std::string barrier_text(const Graph& g, const Barrier& b) {
  std::ostringstream o;
  o << "barrier '" << g.images()[b.image].desc.name << "' " << layout_name(b.old_layout);
  if (b.old_layout != b.new_layout) o << " -> " << layout_name(b.new_layout);
  o << "  " << stage_names(b.src_stages) << "/" << access_mask_names(b.src_access) << " -> "
    << stage_names(b.dst_stages) << "/" << access_mask_names(b.dst_access);
  if (b.base_layer != 0 || b.layer_count != UINT32_MAX)
    o << "  layers " << b.base_layer << "+" << b.layer_count;
  return o.str();
}

// A readable size: bytes, KiB or MiB with one decimal.
std::string size_text(uint64_t bytes) {
  char text[32];
  if (bytes >= (1u << 20))
    std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / double(1u << 20));
  else if (bytes >= 1024)
    std::snprintf(text, sizeof text, "%.1f KiB", double(bytes) / 1024.0);
  else
    std::snprintf(text, sizeof text, "%llu B", static_cast<unsigned long long>(bytes));
  return text;
}

// A lifetime as the dump numbers passes (from 1); the export barriers after
// the last pass are "end".
std::string position_text(const CompiledGraph& c, uint32_t pos) {
  return pos >= c.order.size() ? std::string("end") : std::to_string(pos + 1);
}
std::string lifetime_text(const CompiledGraph& c, const PhysicalImage& ph) {
  return position_text(c, ph.first_use) + "-" + position_text(c, ph.last_use);
}

std::string saving_text(const CompiledGraph& c) {
  if (c.transient_bytes == 0) return "0";
  char text[32];
  std::snprintf(
      text, sizeof text, "%.1f%%",
      100.0 * double(c.transient_bytes - c.aliased_transient_bytes) / double(c.transient_bytes));
  return text;
}

}  // namespace

std::string dump_text(const Graph& g, const CompiledGraph& c) {
  std::ostringstream o;
  o << "graph '" << g.name() << "' output " << c.output_width << "x" << c.output_height << "\n";
  o << "images (" << c.images.size() << " of " << g.images().size() << "):\n";
  for (const PhysicalImage& ph : c.images) {
    const ImageNode& img = g.images()[ph.image];
    o << "  " << img.desc.name << "  " << format_name(img.desc.format) << "  "
      << extent_text(img.desc, &ph);
    if (img.imported)
      o << "  imported" << (img.import_state.contents_valid ? " (contents kept)" : "");
    if (img.export_access) o << "  exported as " << access_name(*img.export_access);
    if (img.declared_format)
      o << "  (format overridden, declared " << format_name(*img.declared_format) << ")";
    o << "  " << size_text(ph.memory.size) << "  life " << lifetime_text(c, ph);
    if (ph.block != UINT32_MAX) o << "  block " << ph.block << " @ " << size_text(ph.offset);
    o << "\n";
  }
  if (!g.buffers().empty()) {
    o << "buffers (" << g.buffers().size() << ", imported, read only):\n";
    for (const BufferNode& b : g.buffers())
      o << "  " << b.name << "  " << size_text(b.size) << "\n";
  }
  o << "passes (" << c.order.size() << " of " << g.passes().size() << "):\n";
  int n = 1;
  for (const PlannedPass& pp : c.order) {
    const Pass& p = g.passes()[pp.pass];
    o << "  " << n++ << ". " << p.name << " (" << pass_type_name(p.type) << ")\n";
    for (const Barrier& b : pp.barriers) o << "       " << barrier_text(g, b) << "\n";
    size_t out = 0;
    for (const ImageUse& u : p.uses) {
      const AccessInfo& info = access_info(u.access);
      const std::string& name = g.images()[u.image.id].desc.name;
      if (info.writes)
        o << "       writes '" << name << "' v" << u.image.version << "->v"
          << p.outputs[out++].version << " as " << info.name << "\n";
      else
        o << "       reads  '" << name << "' v" << u.image.version << " as " << info.name << "\n";
    }
    for (const BufferUse& u : p.buffer_reads)
      o << "       reads  buffer '" << g.buffers()[u.buffer.id].name << "' as "
        << access_name(u.access) << "\n";
  }
  o << "end of frame:\n";
  if (c.final_barriers.empty()) o << "       (no barriers)\n";
  for (const Barrier& b : c.final_barriers) o << "       " << barrier_text(g, b) << "\n";
  size_t barrier_count = c.final_barriers.size();
  for (const PlannedPass& pp : c.order) barrier_count += pp.barriers.size();
  o << "barriers: " << barrier_count << "\n";
  o << "memory ("
    << (c.device_memory ? "sizes the device asks for"
                        : "sizes estimated from format x extent; a device may need more")
    << "):\n";
  for (size_t b = 0; b < c.blocks.size(); ++b) {
    const MemoryBlock& blk = c.blocks[b];
    o << "  block " << b << ": " << size_text(blk.size) << " (memory type " << blk.memory_type
      << "), holds";
    for (size_t k = 0; k < blk.images.size(); ++k) {
      const uint32_t id = blk.images[k];
      const PhysicalImage* ph = c.physical(id);
      o << (k ? ", " : " ") << g.images()[id].desc.name << " @ " << size_text(ph->offset) << " ("
        << lifetime_text(c, *ph) << ")";
    }
    o << "\n";
  }
  o << "  transient: " << size_text(c.transient_bytes) << " without aliasing, "
    << size_text(c.aliased_transient_bytes) << " with (saves " << saving_text(c) << ")"
    << (c.aliasing ? "" : "; aliasing is off") << "\n";
  if (!c.culled.empty()) {
    o << "culled passes:\n";
    for (const CulledPass& cp : c.culled)
      o << "  " << g.passes()[cp.pass].name << ": " << cp.reason << "\n";
  }
  if (!c.culled_images.empty()) {
    o << "culled images:";
    for (uint32_t i : c.culled_images) o << " " << g.images()[i].desc.name;
    o << "\n";
  }
  return o.str();
}

std::string dump_dot(const Graph& g, const CompiledGraph& c) {
  std::ostringstream o;
  std::set<uint32_t> culled;
  for (const CulledPass& cp : c.culled) culled.insert(cp.pass);
  auto quote = [](const std::string& s) {
    std::string q = "\"";
    for (char ch : s) q += (ch == '"' ? std::string("\\\"") : std::string(1, ch));
    return q + "\"";
  };
  o << "digraph " << quote(g.name()) << " {\n  rankdir=LR;\n  node [fontname=\"Helvetica\"];\n";
  for (uint32_t p = 0; p < g.passes().size(); ++p) {
    const Pass& pass = g.passes()[p];
    bool is_culled = culled.count(p) != 0;
    o << "  p" << p << " [shape=box, style="
      << (is_culled ? "\"dashed\", color=gray, fontcolor=gray"
                    : "\"filled\", fillcolor=\"#ffd9a0\"")
      << ", label=" << quote(pass.name + "\\n" + pass_type_name(pass.type)) << "];\n";
  }
  // The versions an edge touches: those a pass reads and those it writes. The
  // version a write-only use replaces (a transient image's v0, which nothing
  // wrote) has no edge and is left out rather than drawn unconnected.
  std::set<std::pair<uint32_t, uint32_t>> versions;
  for (const Pass& pass : g.passes()) {
    for (const ImageUse& u : pass.uses)
      if (access_info(u.access).reads) versions.insert({u.image.id, u.image.version});
    for (const ImageHandle& h : pass.outputs) versions.insert({h.id, h.version});
  }
  for (auto [id, v] : versions) {
    const ImageNode& img = g.images()[id];
    bool exported = img.export_access && v == img.latest_version;
    o << "  i" << id << "_" << v << " [shape=ellipse, label="
      << quote(img.desc.name + " v" + std::to_string(v) + "\\n" +
               std::string(format_name(img.desc.format)))
      << (exported ? ", peripheries=2" : "") << (img.imported ? ", style=bold" : "") << "];\n";
  }
  for (uint32_t b = 0; b < g.buffers().size(); ++b)
    o << "  b" << b
      << " [shape=cylinder, style=bold, label=" << quote(g.buffers()[b].name + "\\nbuffer")
      << "];\n";
  for (uint32_t p = 0; p < g.passes().size(); ++p) {
    const Pass& pass = g.passes()[p];
    bool is_culled = culled.count(p) != 0;
    const char* style = is_culled ? " [color=gray]" : "";
    size_t out = 0;
    for (const ImageUse& u : pass.uses) {
      const AccessInfo& info = access_info(u.access);
      if (info.reads)
        o << "  i" << u.image.id << "_" << u.image.version << " -> p" << p << style << ";\n";
      if (info.writes) {
        const ImageHandle& h = pass.outputs[out++];
        o << "  p" << p << " -> i" << h.id << "_" << h.version << style << ";\n";
      }
    }
    for (const BufferUse& u : pass.buffer_reads)
      o << "  b" << u.buffer.id << " -> p" << p << style << ";\n";
  }
  o << "}\n";
  return o.str();
}

namespace {

std::string json_string(std::string_view s) {
  std::string o = "\"";
  for (char ch : s) {
    switch (ch) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\n':
        o += "\\n";
        break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", ch);
          o += buf;
        } else {
          o += ch;
        }
    }
  }
  return o + "\"";
}

std::string barrier_json(const Graph& g, const Barrier& b) {
  std::ostringstream o;
  o << "{\"image\": " << json_string(g.images()[b.image].desc.name)
    << ", \"old_layout\": " << json_string(layout_name(b.old_layout))
    << ", \"new_layout\": " << json_string(layout_name(b.new_layout))
    << ", \"src_stages\": " << json_string(stage_names(b.src_stages))
    << ", \"src_access\": " << json_string(access_mask_names(b.src_access))
    << ", \"dst_stages\": " << json_string(stage_names(b.dst_stages))
    << ", \"dst_access\": " << json_string(access_mask_names(b.dst_access)) << "}";
  return o.str();
}

}  // namespace

std::string dump_json(const Graph& g, const CompiledGraph& c) {
  std::ostringstream o;
  o << "{\n  \"graph\": " << json_string(g.name()) << ",\n  \"output\": [" << c.output_width << ", "
    << c.output_height << "],\n  \"images\": [";
  for (size_t i = 0; i < c.images.size(); ++i) {
    const PhysicalImage& ph = c.images[i];
    const ImageNode& img = g.images()[ph.image];
    o << (i ? "," : "") << "\n    {\"name\": " << json_string(img.desc.name)
      << ", \"format\": " << json_string(format_name(img.desc.format)) << ", \"extent\": ["
      << ph.width << ", " << ph.height << ", " << ph.depth << "], \"layers\": " << ph.layers
      << ", \"imported\": " << (img.imported ? "true" : "false") << ", \"exported_as\": "
      << (img.export_access ? json_string(access_name(*img.export_access)) : "null")
      << ", \"declared_format\": "
      << (img.declared_format ? json_string(format_name(*img.declared_format)) : "null")
      << ", \"bytes\": " << ph.memory.size << ", \"alignment\": " << ph.memory.alignment
      << ", \"first_pass\": " << ph.first_use << ", \"last_pass\": " << ph.last_use
      << ", \"transient\": " << (ph.transient ? "true" : "false") << ", \"block\": "
      << (ph.block == UINT32_MAX ? std::string("null") : std::to_string(ph.block))
      << ", \"offset\": " << ph.offset << "}";
  }
  o << "\n  ],\n  \"buffers\": [";
  for (size_t i = 0; i < g.buffers().size(); ++i)
    o << (i ? ", " : "") << "{\"name\": " << json_string(g.buffers()[i].name)
      << ", \"bytes\": " << g.buffers()[i].size << "}";
  o << "],\n  \"memory\": {\"aliasing\": " << (c.aliasing ? "true" : "false")
    << ", \"device_sizes\": " << (c.device_memory ? "true" : "false")
    << ", \"transient_bytes\": " << c.transient_bytes
    << ", \"aliased_transient_bytes\": " << c.aliased_transient_bytes << ", \"blocks\": [";
  for (size_t b = 0; b < c.blocks.size(); ++b) {
    o << (b ? ", " : "") << "{\"memory_type\": " << c.blocks[b].memory_type
      << ", \"bytes\": " << c.blocks[b].size << ", \"images\": [";
    for (size_t k = 0; k < c.blocks[b].images.size(); ++k)
      o << (k ? ", " : "") << json_string(g.images()[c.blocks[b].images[k]].desc.name);
    o << "]}";
  }
  o << "]}";
  o << ",\n  \"passes\": [";
  for (size_t k = 0; k < c.order.size(); ++k) {
    const PlannedPass& pp = c.order[k];
    const Pass& p = g.passes()[pp.pass];
    o << (k ? "," : "") << "\n    {\"name\": " << json_string(p.name)
      << ", \"type\": " << json_string(pass_type_name(p.type)) << ", \"barriers\": [";
    for (size_t i = 0; i < pp.barriers.size(); ++i)
      o << (i ? ", " : "") << barrier_json(g, pp.barriers[i]);
    o << "], \"uses\": [";
    size_t out = 0;
    for (size_t i = 0; i < p.uses.size(); ++i) {
      const ImageUse& u = p.uses[i];
      const AccessInfo& info = access_info(u.access);
      o << (i ? ", " : "") << "{\"image\": " << json_string(g.images()[u.image.id].desc.name)
        << ", \"access\": " << json_string(info.name) << ", \"version\": " << u.image.version;
      if (info.writes) o << ", \"writes_version\": " << p.outputs[out++].version;
      o << "}";
    }
    o << "], \"buffer_reads\": [";
    for (size_t i = 0; i < p.buffer_reads.size(); ++i)
      o << (i ? ", " : "")
        << "{\"buffer\": " << json_string(g.buffers()[p.buffer_reads[i].buffer.id].name)
        << ", \"access\": " << json_string(access_name(p.buffer_reads[i].access)) << "}";
    o << "]}";
  }
  o << "\n  ],\n  \"end_of_frame\": [";
  for (size_t i = 0; i < c.final_barriers.size(); ++i)
    o << (i ? ", " : "") << barrier_json(g, c.final_barriers[i]);
  o << "],\n  \"culled_passes\": [";
  for (size_t i = 0; i < c.culled.size(); ++i)
    o << (i ? ", " : "") << "{\"name\": " << json_string(g.passes()[c.culled[i].pass].name)
      << ", \"reason\": " << json_string(c.culled[i].reason) << "}";
  o << "],\n  \"culled_images\": [";
  for (size_t i = 0; i < c.culled_images.size(); ++i)
    o << (i ? ", " : "") << json_string(g.images()[c.culled_images[i]].desc.name);
  o << "]\n}\n";
  return o.str();
}

}  // namespace shafts
