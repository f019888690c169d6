#include "core/raycast.h"

#include <embree3/rtcore.h>

#include "core/error.h"

namespace anthesis::core {

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

namespace {
void set_ray(RTCRay& r, const Vec3& o, const Vec3& d, double tfar, double tnear) {
  r.org_x = static_cast<float>(o.x());
  r.org_y = static_cast<float>(o.y());
  r.org_z = static_cast<float>(o.z());
  r.dir_x = static_cast<float>(d.x());
  r.dir_y = static_cast<float>(d.y());
  r.dir_z = static_cast<float>(d.z());
  r.tnear = static_cast<float>(tnear);
  r.tfar = static_cast<float>(tfar);
  r.mask = 0xFFFFFFFFu;
  r.flags = 0;
  r.time = 0.0f;
  r.id = 0;
}
}  // namespace

RayCaster::RayCaster(const std::vector<core::TriangleMesh>& meshes, const std::vector<bool>& leave_out) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice("threads=0");
  if (!impl_->device) throw IoError("ray casting: cannot create an Embree device");
  impl_->scene = rtcNewScene(impl_->device);
  for (size_t i = 0; i < meshes.size(); ++i) {
    const core::TriangleMesh& m = meshes[i];
    if (m.empty() || (i < leave_out.size() && leave_out[i])) continue;
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.positions.size()));
    auto* ib = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.triangles.size()));
    for (size_t v = 0; v < m.positions.size(); ++v)
      for (int k = 0; k < 3; ++k) vb[3 * v + k] = static_cast<float>(m.positions[v][k]);
    for (size_t t = 0; t < m.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) ib[3 * t + k] = static_cast<unsigned>(m.triangles[t][k]);
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(impl_->scene, g, static_cast<unsigned>(i));
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(impl_->scene);
}

RayCaster::~RayCaster() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

RayHit RayCaster::intersect(const Vec3& origin, const Vec3& dir, double tfar, double tnear) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  set_ray(rh.ray, origin, dir, tfar, tnear);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  RayHit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.hit = true;
  h.t = rh.ray.tfar;
  h.mesh = static_cast<int>(rh.hit.geomID);
  h.triangle = static_cast<int>(rh.hit.primID);
  h.u = rh.hit.u;
  h.v = rh.hit.v;
  const Vec3 ng(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  h.normal = ng.norm() > 0 ? Vec3(ng.normalized()) : Vec3::Zero();
  return h;
}

bool RayCaster::occluded(const Vec3& origin, const Vec3& dir, double tfar, double tnear) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  set_ray(r, origin, dir, tfar, tnear);
  rtcOccluded1(impl_->scene, &ctx, &r);
  return r.tfar < 0.0f;
}


}  // namespace anthesis::core
