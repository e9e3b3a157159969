// A Scene: what a scene script describes once it has been run — elements with ids and checked
// parameters, in the order they were added. Every later stage reads a Scene.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "storey/core/diagnostic.hpp"
#include "storey/script/schema.hpp"
#include "storey/script/value.hpp"

namespace storey::script {

// One parameter of an element: its value in internal units (metres, radians, colours 0..1) and
// the place in a script that gave it.
struct ElementParam {
  std::string name;
  Value value;
  SourceLocation location;
};

class Element {
 public:
  Element(const KindSpec& spec, std::string id, SourceLocation location);

  const std::string& id() const { return id_; }
  const std::string& kind() const { return spec_->name; }
  const KindSpec& spec() const { return *spec_; }
  const SourceLocation& location() const { return location_; }

  // Parameters written in the script (by add, set or change), in the order first given.
  const std::vector<ElementParam>& given() const { return given_; }
  const ElementParam* find_given(std::string_view name) const;
  // The value of a parameter: given, else derived during checking (a wall's height from its
  // level), else the schema default; nullptr when it has none (an optional parameter).
  const Value* value(std::string_view name) const;
  // A value derived during checking that is not a parameter (a path's parsed trajectory).
  const Value* derived(std::string_view name) const;
  // Where the parameter was given, or the element's add statement when it was not.
  const SourceLocation& location_of(std::string_view name) const;

  void set_given(std::string name, Value value, SourceLocation location);
  void set_derived(std::string name, Value value);

 private:
  const KindSpec* spec_;
  std::string id_;
  SourceLocation location_;
  std::vector<ElementParam> given_;
  std::vector<ElementParam> derived_;
};

class Scene {
 public:
  // Elements in the order they were added (removed ones are gone).
  const std::vector<Element>& elements() const { return elements_; }
  std::vector<Element>& mutable_elements() { return elements_; }
  const Element* find(std::string_view id) const;
  Element* find(std::string_view id);
  // The view or path chosen by `navigate start`, or empty.
  const std::string& start() const { return start_; }
  // Directory of the main script; file parameters are already resolved against their own script.
  const std::filesystem::path& base_directory() const { return base_directory_; }
  // Elements placed on the implicit level 'ground' (a script that declares no level).
  bool uses_implicit_level() const { return implicit_level_; }
  // The scripts it was run from: the main script, then each included one once, in the order
  // they were first read.
  const std::vector<std::filesystem::path>& scripts() const { return scripts_; }

  // Building (the interpreter's side).
  Element& add(Element element);
  bool remove(std::string_view id);
  void set_start(std::string id) { start_ = std::move(id); }
  void set_base_directory(std::filesystem::path dir) { base_directory_ = std::move(dir); }
  void set_uses_implicit_level(bool uses) { implicit_level_ = uses; }
  void add_script(std::filesystem::path path) { scripts_.push_back(std::move(path)); }
  void compact();  // drops removed elements (also done now and then by remove)
  std::size_t size() const { return index_.size(); }
  // The first level added (and not removed), or nullptr: the default level of elements.
  const Element* first_level() const;

 private:
  std::vector<Element> elements_;
  std::vector<bool> removed_;
  std::size_t removed_count_ = 0;
  std::size_t first_level_ = static_cast<std::size_t>(-1);  // index in elements_, if any
  std::unordered_map<std::string, std::size_t> index_;
  std::string start_;
  std::filesystem::path base_directory_;
  std::vector<std::filesystem::path> scripts_;
  bool implicit_level_ = false;
};

struct LoadOptions {
  Limits limits;
  // Called now and then with the part of the main script run so far (0..1), for a progress bar.
  std::function<void(double)> progress;
};

// Runs a scene script (and what it includes) and checks the result: every parameter typed and in
// range, every reference resolved, every door inside its wall. Returns std::nullopt when
// diagnostics holds errors.
std::optional<Scene> load_scene(const std::filesystem::path& path, const LoadOptions& options,
                                DiagnosticList& diagnostics);
// The same for script text held in memory; `path` names it in diagnostics and anchors includes.
std::optional<Scene> load_scene_from_string(std::string_view source, const std::string& path,
                                            const LoadOptions& options,
                                            DiagnosticList& diagnostics);

// Every file the scene was made from: its scripts and the files its elements' file parameters
// name (models, textures), each once. A command writes over none of them.
std::vector<std::filesystem::path> input_files(const Scene& scene);

// The id of the level an element stands on ("ground" for the implicit level).
std::string level_of(const Scene& scene, const Element& element);
// That level's element, or nullptr (the implicit level, or a reference to a missing level or to
// an element of another kind, which validation reports).
const Element* level_element(const Scene& scene, const Element& element);
inline constexpr std::string_view kImplicitLevelId = "ground";

// The ground a flight of stairs or a ramp covers, as its mesh does: the rectangle from `at` along
// `yaw` for `length`, `width` wide. Stairs going up cover `count` treads (the top one at the
// upper level's height); going down `count` - 1 (the last riser drops onto the lower level).
struct FlightFootprint {
  double x = 0.0, y = 0.0, yaw = 0.0;  // m, rad
  double length = 0.0, width = 0.0;    // m
  double rise = 0.0;                   // m, of each step for stairs; negative going down
};
// nullopt for an element that is neither, or has no `at`.
std::optional<FlightFootprint> flight_footprint(const Element& element);

}  // namespace storey::script
