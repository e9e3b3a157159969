// Element and Scene, and load_scene: parse, check, run, validate.
#include "storey/script/scene.hpp"

#include <algorithm>
#include <cassert>

#include "interpreter.hpp"
#include "storey/core/file_io.hpp"

namespace storey::script {

Element::Element(const KindSpec& spec, std::string id, SourceLocation location)
    : spec_(&spec), id_(std::move(id)), location_(std::move(location)) {
  given_.reserve(4);  // most elements give a few parameters; growing from zero costs three moves
}

const ElementParam* Element::find_given(std::string_view name) const {
  for (const ElementParam& p : given_) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

const Value* Element::value(std::string_view name) const {
  if (const ElementParam* p = find_given(name)) return &p->value;
  for (const ElementParam& p : derived_) {
    if (p.name == name) return &p.value;
  }
  const ParamSpec* spec = spec_->find(name);
  assert(spec != nullptr && "parameter not in the schema");
  if (spec != nullptr && spec->default_value) return &*spec->default_value;
  return nullptr;
}

const Value* Element::derived(std::string_view name) const {
  for (const ElementParam& p : derived_) {
    if (p.name == name) return &p.value;
  }
  return nullptr;
}

const SourceLocation& Element::location_of(std::string_view name) const {
  if (const ElementParam* p = find_given(name)) return p->location;
  return location_;
}

void Element::set_given(std::string name, Value value, SourceLocation location) {
  for (ElementParam& p : given_) {
    if (p.name == name) {
      p.value = std::move(value);
      p.location = std::move(location);
      return;
    }
  }
  given_.push_back({std::move(name), std::move(value), std::move(location)});
}

void Element::set_derived(std::string name, Value value) {
  for (ElementParam& p : derived_) {
    if (p.name == name) {
      p.value = std::move(value);
      return;
    }
  }
  derived_.push_back({std::move(name), std::move(value), location_});
}

const Element* Scene::find(std::string_view id) const {
  auto it = index_.find(std::string(id));
  return it == index_.end() ? nullptr : &elements_[it->second];
}

Element* Scene::find(std::string_view id) {
  auto it = index_.find(std::string(id));
  return it == index_.end() ? nullptr : &elements_[it->second];
}

Element& Scene::add(Element element) {
  index_[element.id()] = elements_.size();
  if (first_level_ == static_cast<std::size_t>(-1) && element.kind() == "level")
    first_level_ = elements_.size();
  elements_.push_back(std::move(element));
  removed_.push_back(false);
  return elements_.back();
}

bool Scene::remove(std::string_view id) {
  auto it = index_.find(std::string(id));
  if (it == index_.end()) return false;
  const std::size_t at = it->second;
  removed_[at] = true;
  ++removed_count_;
  index_.erase(it);
  if (at == first_level_) {
    first_level_ = static_cast<std::size_t>(-1);
    for (std::size_t i = at + 1; i < elements_.size(); ++i) {
      if (!removed_[i] && elements_[i].kind() == "level") {
        first_level_ = i;
        break;
      }
    }
  }
  // A loop that adds and removes must not grow memory without bound.
  if (removed_count_ > 4096 && removed_count_ > index_.size()) compact();
  return true;
}

void Scene::compact() {
  std::vector<Element> kept;
  kept.reserve(index_.size());
  index_.clear();
  first_level_ = static_cast<std::size_t>(-1);
  for (std::size_t i = 0; i < elements_.size(); ++i) {
    if (removed_[i]) continue;
    if (first_level_ == static_cast<std::size_t>(-1) && elements_[i].kind() == "level")
      first_level_ = kept.size();
    index_[elements_[i].id()] = kept.size();
    kept.push_back(std::move(elements_[i]));
  }
  elements_ = std::move(kept);
  removed_.assign(elements_.size(), false);
  removed_count_ = 0;
}

const Element* Scene::first_level() const {
  return first_level_ == static_cast<std::size_t>(-1) ? nullptr : &elements_[first_level_];
}

std::string level_of(const Scene& scene, const Element& element) {
  if (element.spec().find("level") == nullptr) {
    // Openings stand on their wall's level.
    if (element.spec().find("wall") != nullptr) {
      if (const Element* w = scene.find(element.value("wall")->text)) return level_of(scene, *w);
    }
    return std::string(kImplicitLevelId);
  }
  if (const Value* level = element.value("level")) return level->text;
  if (const Element* first = scene.first_level()) return first->id();
  return std::string(kImplicitLevelId);
}

const Element* level_element(const Scene& scene, const Element& element) {
  const Element* level = scene.find(level_of(scene, element));
  return level != nullptr && level->kind() == "level" ? level : nullptr;
}

std::optional<Scene> load_scene_from_string(std::string_view source, const std::string& path,
                                            const LoadOptions& options,
                                            DiagnosticList& diagnostics) {
  detail::InterpretInfo info;
  std::optional<Scene> scene = detail::interpret(source, path, options, diagnostics, &info);
  if (!scene) return std::nullopt;
  // Whole-scene checks run even after errors in single statements: they find other mistakes,
  // and ids whose statements failed are skipped there.
  detail::validate(*scene, info, options.limits, diagnostics);
  if (diagnostics.has_errors()) return std::nullopt;
  return scene;
}

std::optional<Scene> load_scene(const std::filesystem::path& path, const LoadOptions& options,
                                DiagnosticList& diagnostics) {
  std::string error;
  std::optional<std::string> source = read_file(path, &error);
  if (!source) {
    diagnostics.error({path.string(), 0, 0}, error);
    return std::nullopt;
  }
  return load_scene_from_string(*source, path.string(), options, diagnostics);
}

std::vector<std::filesystem::path> input_files(const Scene& scene) {
  std::vector<std::filesystem::path> files = scene.scripts();
  for (const Element& e : scene.elements()) {
    for (const ParamSpec& p : e.spec().params) {
      if (p.type != ParamType::kFile) continue;
      const Value* v = e.value(p.name);
      if (v == nullptr || v->text.empty()) continue;
      std::filesystem::path file(v->text);
      if (file.is_relative())
        file = std::filesystem::path(e.location_of(p.name).path).parent_path() / file;
      files.push_back(file.lexically_normal());
    }
  }
  std::sort(files.begin() + static_cast<std::ptrdiff_t>(scene.scripts().size()), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  return files;
}

std::optional<FlightFootprint> flight_footprint(const Element& e) {
  const bool stairs = e.kind() == "stairs";
  if (!stairs && e.kind() != "ramp") return std::nullopt;
  const Value* at = e.value("at");
  if (!at || !at->is_tuple() || at->items.size() < 2) return std::nullopt;
  const auto number = [&](const char* name, double fallback) {
    const Value* v = e.value(name);
    return v && v->is_number() ? v->number : fallback;
  };
  FlightFootprint f;
  f.x = at->items[0].number;
  f.y = at->items[1].number;
  f.yaw = number("yaw", 0.0);
  f.width = number("width", 1.0);
  f.rise = number("rise", 0.0);
  if (stairs) {
    const double count = number("count", 1.0);
    f.length = (f.rise < 0.0 ? count - 1.0 : count) * number("tread", 0.28);
  } else {
    f.length = number("length", 0.0);
  }
  return f;
}

}  // namespace storey::script
