#include "world.hpp"

#include <embree3/rtcore.h>
#include <fmt/format.h>

#include <limits>
#include <map>

namespace storey::sim {

World::~World() {
  if (scene_) rtcReleaseScene(static_cast<RTCScene>(scene_));
  if (device_) rtcReleaseDevice(static_cast<RTCDevice>(device_));
}

std::unique_ptr<World> World::create(const renderer::Model& model, std::string* error,
                                     bool with_glass) {
  std::unique_ptr<World> w(new World());
  RTCDevice device = rtcNewDevice(nullptr);
  if (device == nullptr) {
    *error = "cannot start Embree";
    return nullptr;
  }
  w->device_ = device;
  std::vector<float> vertices;
  std::vector<unsigned> indices;
  std::map<int, int> element_of_node;
  for (const renderer::Instance& inst : model.instances) {
    const renderer::Primitive& p = model.primitives[static_cast<std::size_t>(inst.primitive)];
    const renderer::Material* m =
        p.material >= 0 ? &model.materials[static_cast<std::size_t>(p.material)] : nullptr;
    if (!with_glass && m != nullptr && m->alpha_mode == renderer::AlphaMode::kBlend) continue;
    auto [it, added] = element_of_node.emplace(inst.node, static_cast<int>(w->elements_.size()));
    if (added) {
      w->elements_.push_back(model.nodes[static_cast<std::size_t>(inst.node)].name);
      w->element_kinds_.push_back(model.kinds[static_cast<std::size_t>(inst.kind)]);
    }
    const auto base = static_cast<unsigned>(vertices.size() / 3);
    for (std::size_t v = 0; v < p.vertex_count(); ++v) {
      const Eigen::Vector4f g =
          inst.world * Eigen::Vector4f(p.vertices[v * renderer::Primitive::kFloatsPerVertex],
                                       p.vertices[v * renderer::Primitive::kFloatsPerVertex + 1],
                                       p.vertices[v * renderer::Primitive::kFloatsPerVertex + 2],
                                       1.0f);
      // glTF (y up) to storey's world (z up): (x, y, z) = (x_g, -z_g, y_g).
      vertices.insert(vertices.end(), {g.x(), -g.z(), g.y()});
    }
    for (std::uint32_t i : p.indices) indices.push_back(base + i);
    for (std::size_t t = 0; t < p.indices.size() / 3; ++t)
      w->triangle_element_.push_back(it->second);
  }
  RTCScene scene = rtcNewScene(device);
  w->scene_ = scene;
  if (!indices.empty()) {
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          vertices.size() / 3));
    auto* i = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0,
                                                             RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                             indices.size() / 3));
    if (v == nullptr || i == nullptr) {
      *error = "Embree has not enough memory for the world";
      rtcReleaseGeometry(geometry);
      return nullptr;
    }
    std::copy(vertices.begin(), vertices.end(), v);
    std::copy(indices.begin(), indices.end(), i);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
  }
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  rtcCommitScene(scene);
  if (rtcGetDeviceError(device) != RTC_ERROR_NONE) {
    *error = "Embree could not build the world's ray-casting structure";
    return nullptr;
  }
  return w;
}

std::optional<World::Hit> World::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                      double max_distance) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(dir.x());
  rh.ray.dir_y = static_cast<float>(dir.y());
  rh.ray.dir_z = static_cast<float>(dir.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = static_cast<float>(max_distance);
  rh.ray.mask = std::numeric_limits<unsigned>::max();
  rh.ray.flags = 0;
  rh.ray.time = 0.0f;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(static_cast<RTCScene>(scene_), &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  Hit hit;
  hit.distance = rh.ray.tfar;
  hit.face = Eigen::Vector3d(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
  hit.normal = hit.face.dot(dir) > 0 ? Eigen::Vector3d(-hit.face) : hit.face;
  hit.triangle = static_cast<int>(rh.hit.primID);
  return hit;
}

const std::string& World::element_of(int triangle) const {
  return elements_[static_cast<std::size_t>(triangle_element_[static_cast<std::size_t>(triangle)])];
}

const std::string& World::kind_of(int triangle) const {
  return element_kinds_[static_cast<std::size_t>(
      triangle_element_[static_cast<std::size_t>(triangle)])];
}

}  // namespace storey::sim
