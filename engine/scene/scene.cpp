#include "engine/scene/scene.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string_view>
#include <system_error>
#include <vector>

#include "engine/core/text.h"
#include "engine/scene/scene_limits.h"

namespace shafts {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The objects under `extras.shafts` the loader reads (SceneField::object).
constexpr const char* kNodeShafts = "node.extras.shafts";
constexpr const char* kVolume = "node.extras.shafts.volume";
constexpr const char* kSceneShafts = "scene.extras.shafts";
constexpr const char* kAtmosphere = "scene.extras.shafts.atmosphere";
constexpr const char* kRender = "scene.extras.shafts.render";

// Why a uri's file (as the loader opens it: `dir / name`) is not one the
// scene may name, or nothing. Uris name files in the scene's directory or
// below it: an absolute path, or one whose lexically normalised form starts
// with "..", is refused; a ".." that stays inside ("a/../b.bin") is fine.
// Symbolic links are followed: the scene's directory is trusted, its JSON is
// not.
std::optional<std::string> uri_path_problem(const std::string& name) {
  const fs::path p(name);
  if (p.has_root_directory() || p.has_root_name() || p.is_absolute())
    return "path is absolute (uris name files in the scene's directory)";
  const fs::path normal = p.lexically_normal();
  if (!normal.empty() && *normal.begin() == "..") return "path leaves the scene's directory";
  return std::nullopt;
}

// How deep arrays and objects nest in JSON text and about how many values
// it holds (every array and object, and one more per comma: a value after
// each), strings skipped; counted without parsing (or recursion), so any
// text may be measured before a parser sees it.
struct JsonShape {
  size_t depth = 0, values = 0;
};
JsonShape json_shape(const uint8_t* text, size_t size) {
  JsonShape shape;
  size_t depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < size; ++i) {
    const uint8_t c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      shape.depth = std::max(shape.depth, ++depth);
      ++shape.values;
    } else if (c == ',') {
      ++shape.values;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return shape;
}

std::string index_field(const std::string& array, size_t i) {
  return array + "[" + std::to_string(i) + "]";
}

std::string vec_text(const double* v, size_t n) {
  std::string s = "[";
  for (size_t i = 0; i < n; ++i) s += (i ? ", " : "") + json(v[i]).dump();
  return s + "]";
}

// Whole numbers without a trailing ".0", as they were written.
std::string number_text(double v) {
  if (std::abs(v) < 1e15 && v == std::floor(v)) return std::to_string(int64_t(v));
  return json(v).dump();
}

bool all_finite(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

const char* component_type_name(int t) {
  switch (t) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT:
      return "INT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return "FLOAT";
    default:
      return "an unknown component type";
  }
}

const char* type_name(int t) {
  switch (t) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "an unknown type";
  }
}

// An accessor whose every byte has been checked to lie inside its buffer.
struct CheckedAccessor {
  int index = -1;
  const uint8_t* data = nullptr;  // first element
  size_t count = 0;
  size_t stride = 0;
  size_t component_bytes = 0;
};

struct Loader {
  std::string file;  // as given, for messages
  fs::path dir;      // uris are relative to it
  tinygltf::Model model;
  uint64_t bytes_read = 0;
  std::string read_problem;  // the size-limited file reader's last refusal

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    throw SceneError(file, field, problem);
  }

  // ---- files --------------------------------------------------------------

  // Every file read, once each, as opened: what the scene's image depends on.
  std::vector<fs::path> files_read;
  void note_read(const fs::path& path) {
    if (std::find(files_read.begin(), files_read.end(), path) == files_read.end())
      files_read.push_back(path);
  }

  // Reads a whole file after checking it exists, is a file, and fits the
  // limits; returns the problem in words instead when it does not.
  std::optional<std::string> read_file(const fs::path& path, std::vector<uint8_t>& out) {
    if (path.native().find('\0') != std::string::npos) return "has a NUL byte in its name";
    std::error_code ec;
    fs::file_status st = fs::status(path, ec);
    if (!fs::exists(st)) return "does not exist";
    if (fs::is_directory(st)) return "is a directory, not a file";
    if (!fs::is_regular_file(st)) return "is not a regular file";
    uint64_t size = fs::file_size(path, ec);
    if (ec) return "cannot read its size (" + ec.message() + ")";
    if (size > kMaxSceneFileBytes)
      return "is " + std::to_string(size) + " bytes, over the limit of " +
             std::to_string(kMaxSceneFileBytes);
    if (bytes_read + size > kMaxSceneTotalBytes)
      return "would bring the scene's files to " + std::to_string(bytes_read + size) +
             " bytes, over the limit of " + std::to_string(kMaxSceneTotalBytes);
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::string("cannot be opened (") + std::strerror(errno) + ")";
    out.resize(size);
    if (size && !in.read(reinterpret_cast<char*>(out.data()), std::streamsize(size)))
      return "cannot be read";
    bytes_read += size;
    note_read(path);
    return std::nullopt;
  }

  // ---- numbers --------------------------------------------------------------

  double finite_number(const json& j, const std::string& field) const {
    if (!j.is_number()) fail(field, "must be a number, not " + one_line(j.dump()));
    double v = j.get<double>();
    if (!std::isfinite(v)) fail(field, "is not finite");
    return v;
  }

  uint64_t whole_number(const json& j, const std::string& field) const {
    if (!j.is_number_integer()) fail(field, "must be a whole number, not " + one_line(j.dump()));
    if (j.is_number_unsigned()) return j.get<uint64_t>();
    int64_t v = j.get<int64_t>();
    if (v < 0) fail(field, "is negative (" + std::to_string(v) + ")");
    return uint64_t(v);
  }

  uint32_t count_in_range(const json& j, const std::string& field, uint32_t max) const {
    uint64_t v = whole_number(j, field);
    if (v < 1 || v > max) fail(field, std::to_string(v) + " is outside 1.." + std::to_string(max));
    return uint32_t(v);
  }

  glm::dvec3 finite_vec3(const json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != 3) fail(field, "must be an array of 3 numbers");
    return {finite_number(j[0], field + "[0]"), finite_number(j[1], field + "[1]"),
            finite_number(j[2], field + "[2]")};
  }

  // field.key, or field["key"] (JSON-escaped) when the file's key is not a
  // plain name: a key may hold a newline, and the message must stay one line.
  static std::string key_field(const std::string& field, const std::string& key) {
    const bool plain = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
      return std::isalnum(uint8_t(c)) || c == '_';
    });
    if (plain) return field + "." + key;
    return field + "[" + json(key).dump(-1, ' ', false, json::error_handler_t::replace) + "]";
  }

  // Refuses any key of `object` that scene_fields() does not list for `where`.
  void check_known_keys(const json& object, const std::string& field, const char* where) const {
    std::vector<std::string> known;
    for (const SceneField& f : scene_fields())
      if (std::string_view(f.object) == where) known.push_back(f.name);
    for (auto it = object.begin(); it != object.end(); ++it) {
      if (std::find(known.begin(), known.end(), it.key()) == known.end()) {
        std::string list;
        for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
        fail(key_field(field, it.key()), "unknown field (known: " + list + ")");
      }
    }
  }

  // The "shafts" member of an object's extras, or null when there is none.
  json shafts_extras(const std::string& extras_json, const std::string& field) const {
    if (extras_json.empty()) return nullptr;
    json extras = json::parse(extras_json, nullptr, false);
    if (!extras.is_object() || !extras.contains("shafts")) return nullptr;
    const json& s = extras["shafts"];
    if (!s.is_object()) fail(field + ".extras.shafts", "must be an object");
    return s;
  }

  // ---- accessors --------------------------------------------------------------

  // Checks everything tinygltf does not: the index, the types, the count
  // against `max_count`, and that every element lies inside its buffer view
  // and the view inside its buffer.
  CheckedAccessor accessor(int index, const std::string& used_by,
                           std::initializer_list<int> component_types, int type,
                           bool vertex_attribute, uint64_t max_count,
                           const std::string& max_what) const {
    if (index < 0 || size_t(index) >= model.accessors.size())
      fail(used_by, "accessor " + std::to_string(index) + " does not exist (the file has " +
                        std::to_string(model.accessors.size()) + ")");
    const tinygltf::Accessor& a = model.accessors[size_t(index)];
    const std::string field = index_field("accessors", size_t(index));
    if (a.sparse.isSparse) fail(field + ".sparse", "sparse accessors are not supported");
    if (std::find(component_types.begin(), component_types.end(), a.componentType) ==
        component_types.end()) {
      std::string allowed;
      for (int t : component_types)
        allowed += (allowed.empty() ? "" : " or ") + std::string(component_type_name(t));
      fail(field + ".componentType", std::to_string(a.componentType) + " (" +
                                         component_type_name(a.componentType) + ") but " + used_by +
                                         " needs " + allowed);
    }
    if (a.type != type)
      fail(field + ".type",
           std::string(type_name(a.type)) + " but " + used_by + " needs " + type_name(type));
    if (a.normalized) fail(field + ".normalized", "must be false for " + used_by);
    if (a.count == 0) fail(field + ".count", "is zero");
    if (a.count > max_count) fail(field + ".count", std::to_string(a.count) + " " + max_what);
    if (a.bufferView < 0)
      fail(field + ".bufferView", "is missing (an accessor without one is all zeros)");
    if (size_t(a.bufferView) >= model.bufferViews.size())
      fail(field + ".bufferView", "buffer view " + std::to_string(a.bufferView) +
                                      " does not exist (the file has " +
                                      std::to_string(model.bufferViews.size()) + ")");
    const tinygltf::BufferView& view = model.bufferViews[size_t(a.bufferView)];
    const std::string view_field = index_field("bufferViews", size_t(a.bufferView));
    if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
      fail(view_field + ".buffer", "buffer " + std::to_string(view.buffer) +
                                       " does not exist (the file has " +
                                       std::to_string(model.buffers.size()) + ")");
    const size_t buffer_size = model.buffers[size_t(view.buffer)].data.size();
    if (view.byteLength == 0) fail(view_field + ".byteLength", "is zero");
    if (view.byteLength > buffer_size || view.byteOffset > buffer_size - view.byteLength)
      fail(view_field, "bytes " + std::to_string(view.byteOffset) + ".." +
                           std::to_string(view.byteOffset + view.byteLength) +
                           " run past the end of buffers[" + std::to_string(view.buffer) +
                           "], which has " + std::to_string(buffer_size));

    const size_t component_bytes =
        size_t(tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType)));
    const size_t element_bytes =
        component_bytes * size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)));
    size_t stride = element_bytes;
    if (view.byteStride != 0) {
      if (!vertex_attribute)
        fail(view_field + ".byteStride", "must not be set on a view of indices");
      if (view.byteStride < 4 || view.byteStride > 252 || view.byteStride % 4 != 0)
        fail(view_field + ".byteStride",
             std::to_string(view.byteStride) + " is not a multiple of 4 in 4..252");
      if (view.byteStride < element_bytes)
        fail(view_field + ".byteStride", std::to_string(view.byteStride) +
                                             " is less than one element (" +
                                             std::to_string(element_bytes) + " bytes)");
      stride = view.byteStride;
    }
    if (a.byteOffset % component_bytes != 0 ||
        (view.byteOffset + a.byteOffset) % component_bytes != 0)
      fail(field + ".byteOffset",
           "is not aligned to its " + std::to_string(component_bytes) + "-byte components");
    // count <= max_count keeps these products far from overflow.
    const uint64_t end = uint64_t(a.byteOffset) + uint64_t(stride) * (a.count - 1) + element_bytes;
    if (a.byteOffset > view.byteLength || end > view.byteLength)
      fail(field + ".count", std::to_string(a.count) + " elements of " +
                                 std::to_string(element_bytes) + " bytes from byteOffset " +
                                 std::to_string(a.byteOffset) + " need " + std::to_string(end) +
                                 " bytes but " + view_field + " has " +
                                 std::to_string(view.byteLength));

    CheckedAccessor c;
    c.index = index;
    c.data = model.buffers[size_t(view.buffer)].data.data() + view.byteOffset + a.byteOffset;
    c.count = a.count;
    c.stride = stride;
    c.component_bytes = component_bytes;
    return c;
  }

  static std::vector<glm::vec3> read_vec3(const CheckedAccessor& a) {
    std::vector<glm::vec3> out(a.count);
    for (size_t i = 0; i < a.count; ++i) std::memcpy(&out[i], a.data + i * a.stride, 12);
    return out;
  }

  std::vector<uint32_t> read_indices(const CheckedAccessor& a, size_t vertex_count) const {
    std::vector<uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i) {
      const uint8_t* p = a.data + i * a.stride;
      uint32_t v = 0;
      if (a.component_bytes == 1) {
        v = *p;
      } else if (a.component_bytes == 2) {
        uint16_t s;
        std::memcpy(&s, p, 2);
        v = s;
      } else {
        std::memcpy(&v, p, 4);
      }
      if (v >= vertex_count)
        fail(index_field("accessors", size_t(a.index)),
             "index " + std::to_string(v) + " (element " + std::to_string(i) +
                 ") is out of range: the primitive has " + std::to_string(vertex_count) +
                 " vertices");
      out[i] = v;
    }
    return out;
  }

  // ---- nodes ----------------------------------------------------------------

  glm::dmat4 local_transform(size_t i) const {
    const tinygltf::Node& n = model.nodes[i];
    const std::string field = index_field("nodes", i);
    auto check = [&](const std::vector<double>& v, const char* name, size_t need) {
      if (!v.empty() && v.size() != need)
        fail(field + "." + name,
             "has " + std::to_string(v.size()) + " numbers; needs " + std::to_string(need));
      for (double x : v)
        if (!std::isfinite(x))
          fail(field + "." + name, vec_text(v.data(), v.size()) + " is not finite");
    };
    if (!n.matrix.empty()) {
      check(n.matrix, "matrix", 16);
      return glm::make_mat4(n.matrix.data());  // glTF matrices are column-major, as glm's
    }
    check(n.translation, "translation", 3);
    check(n.rotation, "rotation", 4);
    check(n.scale, "scale", 3);
    glm::dmat4 m(1.0);
    if (!n.translation.empty())
      m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
    if (!n.rotation.empty()) {
      glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);  // glTF: x, y, z, w
      // Scale by the largest component first so even 1e308 normalises.
      double largest = std::max({std::abs(q.x), std::abs(q.y), std::abs(q.z), std::abs(q.w)});
      if (!(largest > 0.0)) fail(field + ".rotation", "is a zero quaternion");
      q = q / largest;
      m *= glm::mat4_cast(q / glm::length(q));
    }
    if (!n.scale.empty()) m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    return m;
  }

  // World transforms of every node the scene reaches, in the order reached.
  struct Reached {
    std::vector<size_t> nodes;      // in node index order
    std::vector<glm::dmat4> world;  // by node index
  };

  Reached walk_scene(int scene_index) const {
    Reached r;
    r.world.assign(model.nodes.size(), glm::dmat4(1.0));
    std::vector<uint8_t> seen(model.nodes.size(), 0);
    struct Item {
      int node;
      glm::dmat4 parent;
      std::string referrer;
    };
    std::vector<Item> stack;
    if (scene_index >= 0) {
      const auto& roots = model.scenes[size_t(scene_index)].nodes;
      for (size_t k = roots.size(); k-- > 0;)
        stack.push_back(
            {roots[k], glm::dmat4(1.0), index_field("scenes", size_t(scene_index)) + ".nodes"});
    } else {
      // No scenes: every node that is nobody's child is a root.
      std::vector<uint8_t> is_child(model.nodes.size(), 0);
      for (const auto& n : model.nodes)
        for (int c : n.children)
          if (c >= 0 && size_t(c) < model.nodes.size()) is_child[size_t(c)] = 1;
      for (size_t k = model.nodes.size(); k-- > 0;)
        if (!is_child[k]) stack.push_back({int(k), glm::dmat4(1.0), "nodes"});
    }
    while (!stack.empty()) {
      Item item = std::move(stack.back());
      stack.pop_back();
      if (item.node < 0 || size_t(item.node) >= model.nodes.size())
        fail(item.referrer, "node " + std::to_string(item.node) + " does not exist (the file has " +
                                std::to_string(model.nodes.size()) + ")");
      const size_t i = size_t(item.node);
      if (seen[i])
        fail(index_field("nodes", i),
             "is reached twice from the scene (a cycle, or a node with two parents)");
      seen[i] = 1;
      r.world[i] = item.parent * local_transform(i);
      if (!all_finite(r.world[i]))
        fail(index_field("nodes", i), "its world transform is not finite");
      const auto& children = model.nodes[i].children;
      for (size_t k = children.size(); k-- > 0;)
        stack.push_back({children[k], r.world[i], index_field("nodes", i) + ".children"});
    }
    for (size_t i = 0; i < seen.size(); ++i)
      if (seen[i]) r.nodes.push_back(i);
    return r;
  }

  // A unit direction from a transform, refusing the zero vector a zero scale makes.
  glm::dvec3 direction(const glm::dmat4& world, glm::dvec3 local, size_t node,
                       const std::string& what) const {
    glm::dvec3 d = glm::dvec3(world * glm::dvec4(local, 0.0));
    double len = glm::length(d);
    if (!(len > 1e-12))
      fail(index_field("nodes", node),
           what + " has zero length (a zero scale in the node's transform?)");
    return d / len;
  }

  // ---- the parts of a scene ----------------------------------------------------

  Camera camera(const Reached& r) const {
    for (size_t i : r.nodes) {
      const tinygltf::Node& n = model.nodes[i];
      if (n.camera < 0) continue;
      const std::string field = index_field("nodes", i);
      if (size_t(n.camera) >= model.cameras.size())
        fail(field + ".camera", "camera " + std::to_string(n.camera) +
                                    " does not exist (the file has " +
                                    std::to_string(model.cameras.size()) + ")");
      const tinygltf::Camera& c = model.cameras[size_t(n.camera)];
      if (c.type != "perspective") continue;  // orthographic cameras are not ours
      const std::string cf = index_field("cameras", size_t(n.camera)) + ".perspective";
      const tinygltf::PerspectiveCamera& p = c.perspective;
      Camera cam;
      if (!(std::isfinite(p.yfov) && p.yfov > 0.0 && p.yfov < std::numbers::pi))
        fail(cf + ".yfov", json(p.yfov).dump() + " is not an angle in (0, pi)");
      if (!(std::isfinite(p.znear) && p.znear > 0.0))
        fail(cf + ".znear", json(p.znear).dump() + " is not a positive distance");
      if (p.zfar != 0.0 && !(std::isfinite(p.zfar) && p.zfar > p.znear))
        fail(cf + ".zfar", json(p.zfar).dump() + " is not a distance beyond znear");
      if (p.aspectRatio != 0.0 && !(std::isfinite(p.aspectRatio) && p.aspectRatio > 0.0))
        fail(cf + ".aspectRatio", json(p.aspectRatio).dump() + " is not a positive ratio");
      cam.yfov = p.yfov;
      cam.znear = p.znear;
      if (p.zfar != 0.0) cam.zfar = p.zfar;
      if (p.aspectRatio != 0.0) cam.aspect_ratio = p.aspectRatio;

      const glm::dmat4& m = r.world[i];
      cam.position = glm::dvec3(m[3]);
      cam.forward = direction(m, {0.0, 0.0, -1.0}, i, "the camera's view direction");
      glm::dvec3 up = direction(m, {0.0, 1.0, 0.0}, i, "the camera's up direction");
      up -= glm::dot(up, cam.forward) * cam.forward;  // a sheared transform may tilt it
      if (!(glm::length(up) > 1e-9))
        fail(field, "the camera's up direction is parallel to its view direction");
      cam.up = glm::normalize(up);
      return cam;
    }
    fail("cameras", "no node in the scene has a perspective camera");
  }

  Sun sun(const Reached& r) const {
    std::optional<Sun> found;
    size_t found_node = 0;
    for (size_t i : r.nodes) {
      const tinygltf::Node& n = model.nodes[i];
      auto ext = n.extensions.find("KHR_lights_punctual");
      if (ext == n.extensions.end()) continue;
      const std::string field = index_field("nodes", i) + ".extensions.KHR_lights_punctual.light";
      const tinygltf::Value& v = ext->second;
      if (!v.IsObject() || !v.Has("light") || !v.Get("light").IsNumber())
        fail(field, "is missing or not a number");
      double light_number = v.Get("light").GetNumberAsDouble();
      if (!(light_number >= 0.0 && light_number < double(model.lights.size())) ||
          light_number != std::floor(light_number))
        fail(field, "light " + number_text(light_number) + " does not exist (the file has " +
                        std::to_string(model.lights.size()) + ")");
      const size_t li = size_t(light_number);
      const tinygltf::Light& light = model.lights[li];
      if (light.type != "directional") continue;  // only the sun is ours
      if (found)
        fail(index_field("nodes", i),
             "a second directional light: the sun is already " + index_field("nodes", found_node));
      const std::string lf = index_field("extensions.KHR_lights_punctual.lights", li);
      Sun s;
      if (!light.color.empty()) {
        if (light.color.size() != 3)
          fail(lf + ".color", "has " + std::to_string(light.color.size()) + " numbers; needs 3");
        s.color = {light.color[0], light.color[1], light.color[2]};
        for (int k = 0; k < 3; ++k)
          if (!(std::isfinite(s.color[k]) && s.color[k] >= 0.0))
            fail(lf + ".color",
                 vec_text(light.color.data(), 3) + " is not a colour (finite, >= 0)");
      }
      if (!(std::isfinite(light.intensity) && light.intensity >= 0.0))
        fail(lf + ".intensity", json(light.intensity).dump() + " is not finite and >= 0");
      s.intensity = light.intensity;
      // A directional light shines along its -Z: +Z points to the sun.
      s.direction = direction(r.world[i], {0.0, 0.0, 1.0}, i, "the sun's direction");
      found = s;
      found_node = i;
    }
    if (!found)
      fail("extensions.KHR_lights_punctual",
           "no node in the scene has a directional light (the sun)");
    return *found;
  }

  Terrain terrain(size_t node, const glm::dmat4& world) const {
    const tinygltf::Node& n = model.nodes[node];
    const std::string nf = index_field("nodes", node);
    if (n.mesh < 0) fail(nf + ".mesh", "the terrain node has no mesh");
    if (size_t(n.mesh) >= model.meshes.size())
      fail(nf + ".mesh", "mesh " + std::to_string(n.mesh) + " does not exist (the file has " +
                             std::to_string(model.meshes.size()) + ")");
    const tinygltf::Mesh& mesh = model.meshes[size_t(n.mesh)];
    const std::string mf = index_field("meshes", size_t(n.mesh));
    if (mesh.primitives.empty()) fail(mf + ".primitives", "is empty");

    const glm::dmat3 linear(world);
    if (!(std::abs(glm::determinant(linear)) > 0.0))
      fail(nf, "the terrain's transform has a zero scale");
    const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(linear));

    Terrain t;
    t.node = uint32_t(node);
    bool every_primitive_has_normals = true;
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& prim = mesh.primitives[p];
      const std::string pf = mf + index_field(".primitives", p);
      if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES)
        fail(pf + ".mode", std::to_string(prim.mode) + " but the terrain must be triangles (4)");
      auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end()) fail(pf + ".attributes", "has no POSITION");

      const uint64_t vertices_left = kMaxTerrainVertices - t.mesh.positions.size();
      const uint64_t indices_left = kMaxTerrainIndices - t.mesh.indices.size();
      const std::string over_vertices =
          "vertices: the terrain may have at most " + std::to_string(kMaxTerrainVertices);
      const std::string over_indices =
          "indices: the terrain may have at most " + std::to_string(kMaxTerrainIndices);
      CheckedAccessor pos =
          accessor(pos_it->second, pf + ".attributes.POSITION", {TINYGLTF_COMPONENT_TYPE_FLOAT},
                   TINYGLTF_TYPE_VEC3, true, vertices_left, over_vertices);
      std::vector<glm::vec3> positions = read_vec3(pos);
      std::vector<glm::vec3> normals;
      auto nrm_it = prim.attributes.find("NORMAL");
      if (nrm_it != prim.attributes.end()) {
        CheckedAccessor nrm =
            accessor(nrm_it->second, pf + ".attributes.NORMAL", {TINYGLTF_COMPONENT_TYPE_FLOAT},
                     TINYGLTF_TYPE_VEC3, true, vertices_left, over_vertices);
        if (nrm.count != pos.count)
          fail(pf + ".attributes.NORMAL", std::to_string(nrm.count) + " normals for " +
                                              std::to_string(pos.count) + " positions");
        normals = read_vec3(nrm);
      } else {
        every_primitive_has_normals = false;
      }
      std::vector<uint32_t> indices;
      if (prim.indices >= 0) {
        CheckedAccessor idx =
            accessor(prim.indices, pf + ".indices",
                     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
                     TINYGLTF_TYPE_SCALAR, false, indices_left, over_indices);
        if (idx.count % 3 != 0)
          fail(index_field("accessors", size_t(prim.indices)) + ".count",
               std::to_string(idx.count) + " indices do not make whole triangles");
        indices = read_indices(idx, pos.count);
      } else {
        if (pos.count % 3 != 0)
          fail(pf + ".attributes.POSITION",
               std::to_string(pos.count) + " unindexed vertices do not make whole triangles");
        if (pos.count > indices_left)
          fail(pf + ".attributes.POSITION", std::to_string(pos.count) + " " + over_indices);
        indices.resize(pos.count);
        for (size_t i = 0; i < pos.count; ++i) indices[i] = uint32_t(i);
      }

      const uint32_t base = uint32_t(t.mesh.positions.size());
      const std::string af = index_field("accessors", size_t(pos.index));
      for (size_t i = 0; i < positions.size(); ++i) {
        glm::dvec3 w = glm::dvec3(world * glm::dvec4(glm::dvec3(positions[i]), 1.0));
        glm::vec3 wf(w);
        if (!std::isfinite(wf.x) || !std::isfinite(wf.y) || !std::isfinite(wf.z))
          fail(af,
               "position " + std::to_string(i) + " is not finite (in the file or in the world)");
        t.mesh.positions.push_back(wf);
      }
      for (size_t i = 0; i < normals.size(); ++i) {
        glm::dvec3 w = normal_matrix * glm::dvec3(normals[i]);
        double len = glm::length(w);
        if (!(len > 0.0 && std::isfinite(len)))
          fail(index_field("accessors", size_t(nrm_it->second)),
               "normal " + std::to_string(i) + " is zero or not finite");
        t.mesh.normals.push_back(glm::vec3(w / len));
      }
      for (uint32_t i : indices) t.mesh.indices.push_back(base + i);
    }
    if (!every_primitive_has_normals)
      t.mesh.normals = vertex_normals(t.mesh.positions, t.mesh.indices);
    t.mesh.bounds = bounds_of(t.mesh.positions);
    t.heightmap = recover_heightmap(t.mesh.positions, t.mesh.indices);
    chunk_terrain(t);
    return t;
  }

  CloudVolume clouds(size_t node, const glm::dmat4& world, const json& spec) {
    const std::string field = index_field("nodes", node) + ".extras.shafts.volume";
    if (!spec.is_object()) fail(field, "must be an object");
    check_known_keys(spec, field, kVolume);
    if (!spec.contains("uri") || !spec["uri"].is_string() || spec["uri"].get<std::string>().empty())
      fail(field + ".uri", "is missing or not a file name");
    const std::string uri = spec["uri"].get<std::string>();
    // The system would read the name only up to the NUL: another file.
    if (uri.find('\0') != std::string::npos) fail(field + ".uri", "holds a NUL byte");
    if (auto problem = uri_path_problem(uri)) fail(field + ".uri", *problem);
    if (!spec.contains("dims")) fail(field + ".dims", "is missing");
    const json& dj = spec["dims"];
    if (!dj.is_array() || dj.size() != 3)
      fail(field + ".dims", "must be an array of 3 whole numbers");
    glm::u64vec3 dims;
    for (int a = 0; a < 3; ++a)
      dims[a] = whole_number(dj[size_t(a)], field + ".dims[" + std::to_string(a) + "]");
    if (auto problem = volume_dims_problem(dims)) fail(field + ".dims", *problem);
    VoxelType type = VoxelType::kUint8;
    if (spec.contains("type")) {
      const json& tj = spec["type"];
      std::optional<VoxelType> parsed =
          tj.is_string() ? parse_voxel_type(tj.get<std::string>()) : std::nullopt;
      if (!parsed)
        fail(field + ".type",
             one_line(tj.dump()) + " is not a voxel type (uint8, float16, float32)");
      type = *parsed;
    }
    double scale = 1.0;
    if (spec.contains("density_scale")) {
      scale = finite_number(spec["density_scale"], field + ".density_scale");
      if (scale < 0.0) fail(field + ".density_scale", "is negative");
    }
    if (!(std::abs(glm::determinant(glm::dmat3(world))) > 0.0))
      fail(index_field("nodes", node), "the volume's transform has a zero scale");

    const uint64_t need = dims.x * dims.y * dims.z * voxel_bytes(type);
    if (bytes_read + need > kMaxSceneTotalBytes)
      fail(field + ".uri", "would bring the scene's files over the limit of " +
                               std::to_string(kMaxSceneTotalBytes) + " bytes");
    CloudVolume v;
    try {
      v = read_raw_volume(dir / uri, dims, type, scale);
    } catch (const std::invalid_argument& e) {
      fail(field + ".uri", e.what());
    }
    note_read(dir / uri);
    v.unit_cube_to_world = world;
    return v;
  }

  AtmosphereParams atmosphere(const json& a, const std::string& field) const {
    AtmosphereParams p;
    if (!a.is_object()) fail(field, "must be an object");
    check_known_keys(a, field, kAtmosphere);
    auto number = [&](const char* key, double& out) {
      if (a.contains(key)) out = finite_number(a[key], field + "." + key);
    };
    auto vec3 = [&](const char* key, glm::dvec3& out) {
      if (a.contains(key)) out = finite_vec3(a[key], field + "." + key);
    };
    number("ground_radius", p.ground_radius);
    number("top_radius", p.top_radius);
    vec3("rayleigh_scattering", p.rayleigh_scattering);
    number("rayleigh_scale_height", p.rayleigh_scale_height);
    number("mie_scattering", p.mie_scattering);
    number("mie_extinction", p.mie_extinction);
    number("mie_scale_height", p.mie_scale_height);
    number("mie_g", p.mie_g);
    vec3("sun_irradiance", p.sun_irradiance);
    number("sun_angular_radius", p.sun_angular_radius);

    auto require = [&](bool ok, const char* key, const std::string& problem) {
      if (!ok) fail(field + "." + key, problem);
    };
    require(p.ground_radius > 0.0, "ground_radius", "must be positive");
    require(p.top_radius > p.ground_radius, "top_radius", "must be above ground_radius");
    require(p.rayleigh_scale_height > 0.0, "rayleigh_scale_height", "must be positive");
    require(p.mie_scale_height > 0.0, "mie_scale_height", "must be positive");
    require(glm::all(glm::greaterThanEqual(p.rayleigh_scattering, glm::dvec3(0.0))),
            "rayleigh_scattering", "must not be negative");
    require(p.mie_scattering >= 0.0, "mie_scattering", "must not be negative");
    require(p.mie_extinction >= p.mie_scattering, "mie_extinction",
            "must be at least mie_scattering (extinction = scattering + absorption)");
    require(p.mie_g > -1.0 && p.mie_g < 1.0, "mie_g", "must be in (-1, 1)");
    require(glm::all(glm::greaterThanEqual(p.sun_irradiance, glm::dvec3(0.0))), "sun_irradiance",
            "must not be negative");
    require(p.sun_angular_radius >= 0.0 && p.sun_angular_radius < 0.5 * std::numbers::pi,
            "sun_angular_radius", "must be an angle in [0, pi/2)");
    return p;
  }

  RenderSettings render_settings(const json& r, const std::string& field) const {
    RenderSettings s;
    if (!r.is_object()) fail(field, "must be an object");
    check_known_keys(r, field, kRender);
    if (r.contains("width"))
      s.width = count_in_range(r["width"], field + ".width", kMaxRenderExtent);
    if (r.contains("height"))
      s.height = count_in_range(r["height"], field + ".height", kMaxRenderExtent);
    if (r.contains("shaft_slices"))
      s.shaft_slices = count_in_range(r["shaft_slices"], field + ".shaft_slices", kMaxSlices);
    if (r.contains("cloud_slices"))
      s.cloud_slices = count_in_range(r["cloud_slices"], field + ".cloud_slices", kMaxSlices);
    if (r.contains("method")) {
      if (!r["method"].is_string() || r["method"].get<std::string>().empty())
        fail(field + ".method", "must be a non-empty string");
      s.method = r["method"].get<std::string>();
    }
    // `ambient`, the older key, is the clouds' term (what it always reached);
    // `cloud_ambient` says the same and wins when both are given.
    auto ambient = [&](const char* key) -> std::optional<double> {
      if (!r.contains(key)) return std::nullopt;
      const double a = finite_number(r[key], field + "." + key);
      if (a < 0.0) fail(field + "." + key, "is negative");
      return a;
    };
    s.ambient = ambient("ambient");
    s.cloud_ambient = ambient("cloud_ambient");
    s.terrain_ambient = ambient("terrain_ambient");
    return s;
  }

  // The uris of buffers and images (of a .gltf or a .glb's JSON chunk), as
  // tinygltf will decode and open them, checked before it opens any: each
  // must name a file in the scene's directory (uri_path_problem).
  void check_uri_paths(const json& doc) const {
    for (const char* array : {"buffers", "images"}) {
      if (!doc.contains(array) || !doc[array].is_array()) continue;
      const json& items = doc[array];
      for (size_t i = 0; i < items.size(); ++i) {
        const json& b = items[i];
        if (!b.is_object() || !b.contains("uri") || !b["uri"].is_string()) continue;
        const std::string uri = b["uri"].get<std::string>();
        if (uri.rfind("data:", 0) == 0) continue;
        if (auto problem = uri_path_problem(url_decode(uri)))
          fail(index_field(array, i) + ".uri", *problem);
      }
    }
  }

  // Buffers of a .gltf, checked before tinygltf reads them so that a missing
  // or mis-sized file is named with its buffer.
  void check_external_buffers(const json& doc) const {
    check_uri_paths(doc);
    if (!doc.contains("buffers") || !doc["buffers"].is_array()) return;
    const json& buffers = doc["buffers"];
    for (size_t i = 0; i < buffers.size(); ++i) {
      const json& b = buffers[i];
      const std::string field = index_field("buffers", i);
      if (!b.is_object() || !b.contains("uri") || !b["uri"].is_string()) continue;
      const std::string uri = b["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) continue;
      std::error_code ec;
      const std::string name = url_decode(uri);
      // The system would read the name only up to the NUL: another file.
      if (name.find('\0') != std::string::npos)
        fail(field + ".uri", escape_controls(uri) + " holds a NUL byte once decoded");
      const fs::path p = dir / name;
      if (!fs::is_regular_file(p, ec))
        fail(field + ".uri", escape_controls(uri) + " does not exist or is not a file");
      const uint64_t have = fs::file_size(p, ec);
      if (ec)
        fail(field + ".uri",
             escape_controls(uri) + ": cannot read its size (" + ec.message() + ")");
      if (b.contains("byteLength") && b["byteLength"].is_number_unsigned() &&
          b["byteLength"].get<uint64_t>() != have)
        fail(field + ".byteLength", std::to_string(b["byteLength"].get<uint64_t>()) + " but " +
                                        escape_controls(uri) + " holds " + std::to_string(have) +
                                        " bytes");
    }
  }
};

// tinygltf's file access, routed through the loader's size limits.
bool read_whole_file_limited(std::vector<unsigned char>* out, std::string* err,
                             const std::string& path, void* user) {
  Loader& loader = *static_cast<Loader*>(user);
  std::vector<uint8_t> bytes;
  if (auto problem = loader.read_file(path, bytes)) {
    loader.read_problem = path + " " + *problem;
    if (err) *err = *problem;
    return false;
  }
  out->swap(bytes);  // no copy: a 256 MiB buffer must not take 512 MiB at its peak
  return true;
}

// tinygltf looks for a uri beside the scene and then in the process's
// working directory ("."); only the first is the file the scene names.
bool file_exists(const std::string& path, void* user) {
  if (path.find('\0') != std::string::npos) return false;  // the system would read less of it
  const std::string base = static_cast<const Loader*>(user)->dir.string();
  std::string rest = path;
  if (!base.empty()) {
    const std::string prefix = base.back() == '/' ? base : base + "/";
    if (path.rfind(prefix, 0) != 0) return false;
    rest = path.substr(prefix.size());
  }
  // check_uri_paths refused these already; this holds for any uri tinygltf
  // opens (a .glb whose JSON only tinygltf could parse).
  if (uri_path_problem(rest)) return false;
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

// No "~" or "$VAR" expansion: uris name files beside the scene.
std::string expand_nothing(const std::string& path, void*) { return path; }

bool refuse_writes(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "the scene loader writes no files";
  return false;
}

// The callbacks as the installed tinygltf declares them: 2.9 added
// GetFileSizeInBytes (Debian 13), which 2.6 (Debian 12) lacks.
template <class Callbacks>
Callbacks file_callbacks(Loader& loader) {
  Callbacks c = {};
  c.FileExists = &file_exists;
  c.ExpandFilePath = &expand_nothing;
  c.ReadWholeFile = &read_whole_file_limited;
  c.WriteWholeFile = &refuse_writes;
  // 2.9 asks for a file's size before reading it (and refuses callbacks
  // without this one); the limits stay read_file's, as for every other read.
  // A lambda, so that with 2.6 no unused function is left behind.
  if constexpr (requires { c.GetFileSizeInBytes; })
    c.GetFileSizeInBytes = [](size_t* size, std::string* err, const std::string& path, void*) {
      std::error_code ec;
      const uintmax_t n = fs::file_size(path, ec);
      if (ec) {
        if (err) *err = ec.message();
        return false;
      }
      *size = size_t(n);
      return true;
    };
  c.user_data = &loader;
  return c;
}

// Scenes carry no textures we use; leaving images undecoded keeps a
// malicious image from reaching a decoder.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

}  // namespace

SceneError::SceneError(std::string file_, std::string field_, std::string problem_)
    // The field may hold the file's own words (an unknown key), so it is made
    // one line as the problem is.
    // The file name and the field are shown byte for byte, control bytes
    // escaped; the problem may hold a library's message, whose line breaks
    // become spaces.
    : std::runtime_error(escape_controls(file_) + ": " + escape_controls(field_) + ": " +
                         one_line(problem_)),
      file(std::move(file_)),
      field(escape_controls(field_)),
      problem(one_line(std::move(problem_))) {}

namespace {

// A default as the table prints it (number_text: as a scene would write it).
std::string default_text(double v) { return "default " + number_text(v); }
std::string default_text(const glm::dvec3& v) {
  return "default [" + number_text(v.x) + ", " + number_text(v.y) + ", " + number_text(v.z) + "]";
}

}  // namespace

const std::vector<SceneField>& scene_fields() {
  static const std::vector<SceneField> fields = [] {
    const AtmosphereParams a;
    const std::string slices = "1.." + std::to_string(kMaxSlices);
    const std::string extent = "1.." + std::to_string(kMaxRenderExtent);
    return std::vector<SceneField>{
        {kNodeShafts, "terrain", "true or false",
         "true: this node's mesh is the terrain (one node)"},
        {kNodeShafts, "volume", "an object", "this node holds the cloud volume (one node)"},
        {kVolume, "uri", "a file name",
         "the raw voxel file, relative to the scene file and inside its directory; required"},
        {kVolume, "dims", "3 whole numbers",
         "voxels along x, y, z; required, each 1.." + std::to_string(kMaxVolumeVoxelsPerAxis) +
             ", at most " + std::to_string(kMaxVolumeVoxels) + " in all"},
        {kVolume, "type", "uint8, float16 or float32", "the voxels' type; default uint8"},
        {kVolume, "density_scale", ">= 0", "density = raw value (uint8: / 255) x this; default 1"},
        {kSceneShafts, "atmosphere", "an object",
         "the atmosphere; any field left out keeps Earth's"},
        {kSceneShafts, "render", "an object",
         "render settings; any field left out is the renderer's default"},
        {kAtmosphere, "ground_radius", "> 0", "m; " + default_text(a.ground_radius)},
        {kAtmosphere, "top_radius", "> ground_radius", "m; " + default_text(a.top_radius)},
        {kAtmosphere, "rayleigh_scattering", "3 numbers >= 0",
         "1/m at sea level; " + default_text(a.rayleigh_scattering)},
        {kAtmosphere, "rayleigh_scale_height", "> 0",
         "m; " + default_text(a.rayleigh_scale_height)},
        {kAtmosphere, "mie_scattering", ">= 0",
         "1/m at sea level; " + default_text(a.mie_scattering)},
        {kAtmosphere, "mie_extinction", ">= mie_scattering",
         "1/m (scattering + absorption); " + default_text(a.mie_extinction)},
        {kAtmosphere, "mie_scale_height", "> 0", "m; " + default_text(a.mie_scale_height)},
        {kAtmosphere, "mie_g", "in (-1, 1)",
         "the Mie phase function's asymmetry g; " + default_text(a.mie_g)},
        {kAtmosphere, "sun_irradiance", "3 numbers >= 0",
         default_text(a.sun_irradiance) + "; the sun light's color x intensity is multiplied in"},
        {kAtmosphere, "sun_angular_radius", "in [0, pi/2)",
         "rad; " + default_text(a.sun_angular_radius)},
        {kRender, "width", extent, "output width in pixels"},
        {kRender, "height", extent, "output height in pixels"},
        {kRender, "shaft_slices", slices, "sampling slices for shafts (paper §5, Fig. 7)"},
        {kRender, "cloud_slices", slices, "sampling slices for clouds (paper §4.2 uses 83)"},
        {kRender, "method", "a non-empty string", "shaft method, as `render --method` names it"},
        {kRender, "ambient", ">= 0", "older name of cloud_ambient (cloud_ambient wins)"},
        {kRender, "terrain_ambient", ">= 0", "the terrain's skylight, a fraction of the sun's"},
        {kRender, "cloud_ambient", ">= 0",
         "the clouds' constant ambient term (paper §7), a fraction of the sunlight"},
    };
  }();
  return fields;
}

Scene load_scene(const fs::path& path) {
  Loader L;
  L.file = path.string();
  L.dir = path.parent_path();

  std::vector<uint8_t> bytes;
  if (auto problem = L.read_file(path, bytes)) L.fail("file", *problem);
  if (bytes.empty()) L.fail("file", "is empty");
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;

  // Before anything parses it: the JSON (a .glb's first chunk, as far as the
  // file holds it) must not nest deeper, or hold more values, than the limits.
  {
    size_t begin = 0, length = bytes.size();
    if (binary) {
      uint32_t chunk0 = 0;
      if (bytes.size() >= 16) std::memcpy(&chunk0, bytes.data() + 12, 4);
      begin = std::min<size_t>(20, bytes.size());
      length = std::min<size_t>(chunk0, bytes.size() - begin);
    }
    const JsonShape shape = json_shape(bytes.data() + begin, length);
    const char* field = binary ? "glb" : "json";
    if (shape.depth > kMaxJsonDepth)
      L.fail(field, "arrays and objects nest " + std::to_string(shape.depth) +
                        " deep, over the limit of " + std::to_string(kMaxJsonDepth));
    if (shape.values > kMaxJsonValues)
      L.fail(field, "holds about " + std::to_string(shape.values) +
                        " values (arrays, objects and their items), over the limit of " +
                        std::to_string(kMaxJsonValues));
  }

  if (!binary) {
    // Parse once ourselves for a precise message; tinygltf's is vaguer.
    json doc;
    try {
      doc = json::parse(bytes.begin(), bytes.end());
    } catch (const json::exception& e) {
      std::string what = e.what();
      size_t close = what.find("] ");
      L.fail("json", close == std::string::npos ? what : what.substr(close + 2));
    }
    if (!doc.is_object()) L.fail("json", "the top level is not an object");
    L.check_external_buffers(doc);
  } else if (bytes.size() >= 20) {
    // A .glb may name external buffers and images too: its JSON chunk's uris
    // are checked the same way (a chunk that does not parse is tinygltf's to
    // refuse).
    uint32_t chunk0 = 0;
    std::memcpy(&chunk0, bytes.data() + 12, 4);
    const size_t length = std::min<size_t>(chunk0, bytes.size() - 20);
    json doc = json::parse(bytes.begin() + 20, bytes.begin() + 20 + std::ptrdiff_t(length), nullptr,
                           false);
    if (doc.is_object()) L.check_uri_paths(doc);
  }

  tinygltf::TinyGLTF gltf;
  gltf.SetFsCallbacks(file_callbacks<tinygltf::FsCallbacks>(L));
  gltf.SetImageLoader(&skip_image, nullptr);
  gltf.SetStoreOriginalJSONForExtrasAndExtensions(true);
  std::string err, warn;
  bool ok = false;
  try {
    const std::string base = L.dir.string();
    ok = binary ? gltf.LoadBinaryFromMemory(&L.model, &err, &warn, bytes.data(),
                                            unsigned(bytes.size()), base)
                : gltf.LoadASCIIFromString(&L.model, &err, &warn,
                                           reinterpret_cast<const char*>(bytes.data()),
                                           unsigned(bytes.size()), base);
  } catch (const std::exception& e) {
    ok = false;
    err = e.what();
  }
  if (!ok) {
    if (!L.read_problem.empty()) L.fail("buffers", L.read_problem);
    L.fail(binary ? "glb" : "gltf", err.empty() ? "tinygltf refused the file" : err);
  }
  bytes = {};
  const tinygltf::Model& model = L.model;

  if (model.asset.version.rfind("2.", 0) != 0)
    L.fail("asset.version", "\"" + model.asset.version + "\" is not glTF 2");
  for (const std::string& ext : model.extensionsRequired)
    if (ext != "KHR_lights_punctual")
      L.fail("extensionsRequired", "\"" + ext + "\" is not supported");

  int scene_index = model.defaultScene;
  if (scene_index >= 0 && size_t(scene_index) >= model.scenes.size())
    L.fail("scene", "scene " + std::to_string(scene_index) + " does not exist (the file has " +
                        std::to_string(model.scenes.size()) + ")");
  if (scene_index < -1) L.fail("scene", "is negative");
  if (scene_index < 0 && !model.scenes.empty()) scene_index = 0;

  const Loader::Reached reached = L.walk_scene(scene_index);

  Scene scene;
  scene.path = path.string();
  scene.name = scene_index >= 0 && !model.scenes[size_t(scene_index)].name.empty()
                   ? model.scenes[size_t(scene_index)].name
                   : path.stem().string();
  scene.camera = L.camera(reached);
  scene.sun = L.sun(reached);

  std::optional<size_t> terrain_node, volume_node;
  for (size_t i : reached.nodes) {
    const std::string nf = index_field("nodes", i);
    json s = L.shafts_extras(model.nodes[i].extras_json_string, nf);
    if (s.is_null()) continue;
    L.check_known_keys(s, nf + ".extras.shafts", kNodeShafts);
    if (s.contains("terrain")) {
      if (!s["terrain"].is_boolean())
        L.fail(nf + ".extras.shafts.terrain", "must be true or false");
      if (s["terrain"].get<bool>()) {
        if (terrain_node)
          L.fail(nf + ".extras.shafts.terrain",
                 "a second terrain: the terrain is already " + index_field("nodes", *terrain_node));
        terrain_node = i;
        scene.terrain = L.terrain(i, reached.world[i]);
      }
    }
    if (s.contains("volume")) {
      if (volume_node)
        L.fail(nf + ".extras.shafts.volume", "a second cloud volume: the volume is already " +
                                                 index_field("nodes", *volume_node));
      volume_node = i;
      scene.clouds = L.clouds(i, reached.world[i], s["volume"]);
    }
  }

  if (scene_index >= 0) {
    const std::string sf = index_field("scenes", size_t(scene_index));
    json s = L.shafts_extras(model.scenes[size_t(scene_index)].extras_json_string, sf);
    if (!s.is_null()) {
      L.check_known_keys(s, sf + ".extras.shafts", kSceneShafts);
      if (s.contains("atmosphere"))
        scene.atmosphere = L.atmosphere(s["atmosphere"], sf + ".extras.shafts.atmosphere");
      if (s.contains("render"))
        scene.settings = L.render_settings(s["render"], sf + ".extras.shafts.render");
    }
  }
  scene.atmosphere.sun_irradiance *= scene.sun.color * scene.sun.intensity;
  scene.files = std::move(L.files_read);
  return scene;
}

}  // namespace shafts
