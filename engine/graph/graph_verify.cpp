#include "engine/graph/graph_verify.h"

#include <algorithm>
#include <sstream>

namespace shafts {
namespace {

bool covers(uint64_t have, uint64_t need) { return (have & need) == need; }

VkAccessFlags2 write_bits(VkAccessFlags2 a) {
  return a & (VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT |
              VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT);
}

// What has happened to an image, as far as synchronization goes.
struct Tracked {
  VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
  bool contents = false;       // holds data someone may read
  bool pending_write = false;  // a write later accesses must be ordered after
  VkPipelineStageFlags2 write_stages = 0;
  VkAccessFlags2 write_access = 0;
  VkPipelineStageFlags2 visible_stages = 0;  // the write is available and visible here
  VkAccessFlags2 visible_access = 0;
  VkPipelineStageFlags2 read_stages = 0;      // reads since the write
  VkPipelineStageFlags2 war_safe_stages = 0;  // stages ordered after those reads
};

struct Replay {
  const Graph& g;
  std::vector<Tracked> t;
  std::vector<std::string> problems;
  // Per image: the images that held its memory before it and whose accesses
  // its first barrier must still be ordered after (emptied by that barrier).
  std::vector<std::vector<uint32_t>> handover;

  // Whether barrier `b` orders everything done to the image tracked in `s`
  // before it: the last write executed and made available, every read since.
  static bool ordered_after(const Tracked& s, const Barrier& b) {
    bool write_ordered = !s.pending_write || covers(b.src_stages, s.write_stages) ||
                         (b.src_stages & s.visible_stages);
    bool write_available = !s.pending_write || covers(b.src_access, s.write_access) ||
                           (s.visible_access != 0 && (b.src_stages & s.visible_stages));
    VkPipelineStageFlags2 reach = b.src_stages;
    if (b.src_stages & s.war_safe_stages) reach |= s.war_safe_stages;
    return write_ordered && write_available && covers(reach, s.read_stages);
  }

  void check_handover(const Barrier& b, const std::string& where) {
    std::vector<uint32_t>& prev = handover[b.image];
    if (prev.empty() || b.old_layout != VK_IMAGE_LAYOUT_UNDEFINED) return;
    for (uint32_t p : prev)
      if (!ordered_after(t[p], b))
        problems.push_back(where + ": " + name(b.image) + " takes over the memory of " + name(p) +
                           " with a barrier not ordered after its accesses in " +
                           stage_names(t[p].write_stages | t[p].read_stages));
    prev.clear();
  }

  std::string name(uint32_t i) const { return "'" + g.images()[i].desc.name + "'"; }

  void barrier(const Barrier& b, const std::string& where) {
    check_handover(b, where);
    Tracked& s = t[b.image];
    bool transition = b.old_layout != b.new_layout;
    if (b.old_layout != VK_IMAGE_LAYOUT_UNDEFINED && b.old_layout != s.layout)
      problems.push_back(where + ": barrier on " + name(b.image) + " says old layout " +
                         std::string(layout_name(b.old_layout)) + " but the image is in " +
                         std::string(layout_name(s.layout)));
    // The execution dependency reaches the barrier if its source scope holds
    // the earlier accesses, directly or through a previous barrier's
    // destination scope (a dependency chain).
    auto reached = [&](VkPipelineStageFlags2 stages) {
      return stages == 0 || (b.src_stages & (stages | s.visible_stages | s.war_safe_stages)) != 0;
    };
    bool write_ordered = !s.pending_write || (covers(b.src_stages, s.write_stages) ||
                                              (b.src_stages & s.visible_stages));
    bool write_available = !s.pending_write || covers(b.src_access, s.write_access) ||
                           (s.visible_access != 0 && (b.src_stages & s.visible_stages));
    if (transition) {
      // A layout transition reads and writes the whole image: it must come
      // after the last write (with its memory available) and after every read.
      if (!write_ordered || !write_available)
        problems.push_back(where + ": layout transition of " + name(b.image) +
                           " is not ordered after the write in " + stage_names(s.write_stages));
      if (s.read_stages && !covers(b.src_stages | s.war_safe_stages, s.read_stages) &&
          !reached(s.read_stages))
        problems.push_back(where + ": layout transition of " + name(b.image) +
                           " is not ordered after reads in " + stage_names(s.read_stages));
      if (b.old_layout == VK_IMAGE_LAYOUT_UNDEFINED) s.contents = false;
      s.layout = b.new_layout;
      // After the transition the image is as if written by it, visible to dst.
      s.pending_write = true;
      s.write_stages = b.dst_stages;
      s.write_access = 0;
      s.visible_stages = b.dst_stages;
      s.visible_access = b.dst_access;
      s.read_stages = 0;
      s.war_safe_stages = b.dst_stages;
      return;
    }
    if (s.pending_write && write_ordered && write_available) {
      s.visible_stages |= b.dst_stages;
      s.visible_access |= b.dst_access;
    }
    if (s.read_stages &&
        (covers(b.src_stages, s.read_stages) || (b.src_stages & s.war_safe_stages)))
      s.war_safe_stages |= b.dst_stages;
  }

  void use(uint32_t image, Access access, const std::string& where) {
    for (uint32_t p : handover[image])
      problems.push_back(where + " uses " + name(image) + ", which shares memory with " + name(p) +
                         ", with no barrier from UNDEFINED ordering it after " + name(p) +
                         "'s accesses");
    handover[image].clear();
    Tracked& s = t[image];
    const AccessInfo& info = access_info(access);
    if (s.layout != info.layout)
      problems.push_back(where + " uses " + name(image) + " as " + std::string(info.name) +
                         " in layout " + std::string(layout_name(info.layout)) + " but it is in " +
                         std::string(layout_name(s.layout)));
    if (info.reads && !s.contents)
      problems.push_back(where + " reads " + name(image) + " whose contents are undefined");
    if (s.pending_write && (info.reads || info.writes)) {
      bool ok = covers(s.visible_stages, info.stages) &&
                (info.writes && !info.reads
                     ? true
                     : covers(s.visible_access, info.access & ~write_bits(info.access)));
      if (!ok)
        problems.push_back(where + " " + (info.reads ? "reads" : "writes") + " " + name(image) +
                           " as " + std::string(info.name) + " after a write in " +
                           stage_names(s.write_stages) + " with no barrier covering it");
    }
    if (info.writes && s.read_stages && !covers(s.war_safe_stages, info.stages))
      problems.push_back(where + " writes " + name(image) + " after reads in " +
                         stage_names(s.read_stages) + " with no barrier ordering it after them");
    if (info.writes) {
      s.contents = true;
      s.pending_write = true;
      s.write_stages = info.stages;
      s.write_access = write_bits(info.access);
      s.visible_stages = s.visible_access = 0;
      s.read_stages = 0;
      s.war_safe_stages = 0;
    } else {
      s.read_stages |= info.stages;
    }
  }
};

}  // namespace

namespace {

// The memory plan on its own terms: every image in a block is transient and
// inside the block, and two images whose bytes overlap are never both live at
// one position of the order. Lifetimes are recomputed from the order, not
// taken from the plan. Fills `handover` with each image's predecessors.
void verify_memory(const Graph& g, const CompiledGraph& c, Replay& r) {
  const uint32_t end = uint32_t(c.order.size());
  std::vector<uint32_t> first(g.images().size(), UINT32_MAX), last(g.images().size(), 0);
  auto live = [&](uint32_t i, uint32_t pos) {
    first[i] = std::min(first[i], pos);
    last[i] = std::max(last[i], pos);
  };
  for (uint32_t pos = 0; pos < end; ++pos)
    for (const ImageUse& u : g.passes()[c.order[pos].pass].uses) live(u.image.id, pos);
  for (uint32_t i = 0; i < g.images().size(); ++i)
    if (g.images()[i].export_access) live(i, end);
  std::vector<const PhysicalImage*> in_blocks;
  for (const PhysicalImage& ph : c.images) {
    if (ph.block == UINT32_MAX) continue;
    const ImageNode& img = g.images()[ph.image];
    if (ph.block >= c.blocks.size()) {
      r.problems.push_back("memory: " + r.name(ph.image) + " is in a block the plan lacks");
      continue;
    }
    if (img.imported || img.export_access)
      r.problems.push_back("memory: " + r.name(ph.image) +
                           " is imported or exported but shares a block");
    if (ph.offset + ph.memory.size > c.blocks[ph.block].size)
      r.problems.push_back("memory: " + r.name(ph.image) + " ends past its block");
    if (ph.memory.alignment > 1 && ph.offset % ph.memory.alignment != 0)
      r.problems.push_back("memory: " + r.name(ph.image) + " is at a misaligned offset");
    in_blocks.push_back(&ph);
  }
  for (const PhysicalImage* a : in_blocks)
    for (const PhysicalImage* b : in_blocks) {
      if (a->image >= b->image || a->block != b->block) continue;
      if (!(a->offset < b->offset + b->memory.size && b->offset < a->offset + a->memory.size))
        continue;
      uint32_t i = a->image, j = b->image;
      if (first[i] <= last[j] && first[j] <= last[i]) {
        r.problems.push_back("memory: " + r.name(i) + " and " + r.name(j) +
                             " share bytes of block " + std::to_string(a->block) +
                             " and are both live at pass position " +
                             std::to_string(std::max(first[i], first[j]) + 1));
        continue;
      }
      if (last[i] < first[j])
        r.handover[j].push_back(i);
      else
        r.handover[i].push_back(j);
    }
}

}  // namespace

std::vector<std::string> verify_plan(const Graph& g, const CompiledGraph& c) {
  Replay r{g, std::vector<Tracked>(g.images().size()), {}, {}};
  r.handover.resize(g.images().size());
  verify_memory(g, c, r);
  for (uint32_t i = 0; i < g.images().size(); ++i) {
    const ImageNode& img = g.images()[i];
    if (img.imported && img.import_state.last_access != Access::None)
      r.t[i].layout = access_info(img.import_state.last_access).layout;
    r.t[i].contents = img.imported && img.import_state.contents_valid;
  }
  for (const PlannedPass& pp : c.order) {
    const Pass& p = g.passes()[pp.pass];
    std::string where = "pass '" + p.name + "'";
    for (const Barrier& b : pp.barriers) r.barrier(b, where);
    for (const ImageUse& u : p.uses) r.use(u.image.id, u.access, where);
  }
  for (const Barrier& b : c.final_barriers) r.barrier(b, "end of frame");
  for (uint32_t i = 0; i < g.images().size(); ++i) {
    const ImageNode& img = g.images()[i];
    if (!img.export_access) continue;
    const AccessInfo& info = access_info(*img.export_access);
    const Tracked& s = r.t[i];
    if (s.layout != info.layout)
      r.problems.push_back("export of " + r.name(i) + " as " + std::string(info.name) +
                           " ends in layout " + std::string(layout_name(s.layout)));
    else if (s.pending_write && !covers(s.visible_stages, info.stages))
      r.problems.push_back("export of " + r.name(i) + " as " + std::string(info.name) +
                           ": the last write is not visible to " + stage_names(info.stages));
  }
  return r.problems;
}

}  // namespace shafts
