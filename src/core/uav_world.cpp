#include "uav_fusion_nav/core/uav_world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

// ODE places the plane-2D joint's plane at z = 0; the world's z = altitude maps to ODE's z = 0.
// All geoms are stored at (world z - altitude).

namespace {

/// ODE needs one library init and per-thread data in every thread that steps or collides (the
/// batch simulator's workers, Python threads): cheap to check on every call.
void initOde() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  thread_local bool thread_ready = false;
  if (!thread_ready) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    thread_ready = true;
  }
}

double clampAbs(double v, double limit) { return std::clamp(v, -limit, limit); }

double approach(double current, double target, double max_delta) {
  return current + std::clamp(target - current, -max_delta, max_delta);
}

/// One step of the velocity loop on one speed: toward the clamped command, through the
/// first-order lag where there is one, by at most max_delta.
double track(const UavConfig& c, double current, double cmd, double limit, double max_delta) {
  double target = clampAbs(cmd, limit);
  if (c.velocity_lag_s > 0.0) {
    target = current + (target - current) * (1.0 - std::exp(-c.dt_s / c.velocity_lag_s));
  }
  return approach(current, target, max_delta);
}

struct ContactQuery {
  bool hit = false;
};

void contactCallback(void* data, dGeomID a, dGeomID b) {
  dContactGeom contact;
  if (dCollide(a, b, 1, &contact, sizeof(dContactGeom)) > 0)
    static_cast<ContactQuery*>(data)->hit = true;
}

struct RayQuery {
  double best;
};

void rayCallback(void* data, dGeomID a, dGeomID b) {
  dContactGeom contact;
  if (dCollide(a, b, 1, &contact, sizeof(dContactGeom)) > 0) {
    auto* q = static_cast<RayQuery*>(data);
    q->best = std::min(q->best, static_cast<double>(contact.depth));
  }
}

}  // namespace

void UavConfig::validate() const {
  validateFields(kUavFields, *this, "uav.");
  validateFields(kUavIntFields, *this, "uav.");
}

int UavConfig::commandDelaySteps() const {
  return static_cast<int>(std::lround(command_delay_s / dt_s));
}

UavState predictStep(const UavConfig& c, const UavState& s, double v_cmd, double w_cmd) {
  UavState n = s;
  n.v_mps = track(c, s.v_mps, v_cmd, c.v_max_mps, c.accel_max_mps2 * c.dt_s);
  n.w_radps = track(c, s.w_radps, w_cmd, c.w_max_radps, c.yaw_accel_max_radps2 * c.dt_s);
  n.x_m = s.x_m + n.v_mps * std::cos(s.yaw_rad) * c.dt_s;
  n.y_m = s.y_m + n.v_mps * std::sin(s.yaw_rad) * c.dt_s;
  n.yaw_rad = wrapAngle(s.yaw_rad + n.w_radps * c.dt_s);
  return n;
}

UavWorld::UavWorld(const UavConfig& config) : config_(config) {
  config_.validate();
  initOde();
  world_ = dWorldCreate();
  // A threading implementation per world: ODE's default one is shared by all worlds and breaks
  // when the batch simulator steps worlds on several threads at once.
  threading_ = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(world_, dThreadingImplementationGetFunctions(threading_),
                                       threading_);
  dWorldSetGravity(world_, 0, 0, 0);  // altitude is held by the plane-2D joint
  space_ = dHashSpaceCreate(nullptr);
  ground_ = dCreatePlane(space_, 0, 0, 1, -config_.altitude_m);
  body_ = dBodyCreate(world_);
  dMass m;
  dMassSetSphereTotal(&m, config_.mass_kg, config_.radius_m);
  dBodySetMass(body_, &m);
  dBodySetFiniteRotationMode(body_, 1);                  // exact yaw += w dt, as in predictStep
  uav_geom_ = dCreateSphere(nullptr, config_.radius_m);  // not in space_: queried against it
  dGeomSetBody(uav_geom_, body_);
  plane_ = dJointCreatePlane2D(world_, nullptr);
  dJointAttach(plane_, body_, nullptr);
  // Velocity motors strong enough to reach the rate-limited target within one step.
  const double fmax = config_.mass_kg * 1e4;
  dJointSetPlane2DXParam(plane_, dParamFMax, fmax);
  dJointSetPlane2DYParam(plane_, dParamFMax, fmax);
  dJointSetPlane2DAngleParam(plane_, dParamFMax, fmax);
  resetUav(0, 0, 0);
}

UavWorld::~UavWorld() {
  clearMoving();
  for (dGeomID g : obstacle_geoms_) dGeomDestroy(g);
  dGeomDestroy(uav_geom_);
  dGeomDestroy(ground_);
  dJointDestroy(plane_);
  dBodyDestroy(body_);
  dSpaceDestroy(space_);
  dWorldSetStepThreadingImplementation(world_, nullptr, nullptr);
  dWorldDestroy(world_);
  dThreadingFreeImplementation(threading_);
}

namespace {
dGeomID createPrism(dSpaceID space, const Obstacle& o) {
  if (o.shape == ObstacleShape::kCylinder) return dCreateCylinder(space, o.radius_m, o.height_m);
  return dCreateBox(space, o.size_x_m, o.size_y_m, o.height_m);  // cylinders' axis is z too
}
}  // namespace

void UavWorld::setObstacles(const std::vector<Obstacle>& obstacles,
                            const std::vector<Obstacle>& moving) {
  initOde();
  clearMoving();
  for (dGeomID g : obstacle_geoms_) dGeomDestroy(g);
  obstacle_geoms_.clear();
  for (const Obstacle& o : obstacles) {
    dGeomID g = createPrism(space_, o);
    if (o.shape == ObstacleShape::kBox) {
      dMatrix3 R;
      dRFromAxisAndAngle(R, 0, 0, 1, o.yaw_rad);
      dGeomSetRotation(g, R);
    }
    dGeomSetPosition(g, o.x_m, o.y_m, 0.5 * o.height_m - config_.altitude_m);
    obstacle_geoms_.push_back(g);
  }
  // Moving obstacles: kinematic bodies (ODE moves them with their velocity, nothing pushes them).
  for (const Obstacle& o : moving) {
    dBodyID b = dBodyCreate(world_);
    dBodySetKinematic(b);
    dGeomID g = createPrism(space_, o);
    dGeomSetBody(g, b);
    dMatrix3 R;
    dRFromAxisAndAngle(R, 0, 0, 1, o.shape == ObstacleShape::kBox ? o.yaw_rad : 0.0);
    dBodySetRotation(b, R);
    moving_.push_back({b, g, 0.5 * o.height_m - config_.altitude_m});
    moveObstacle(moving_.size() - 1, o.x_m, o.y_m, 0.0, 0.0);
  }
}

void UavWorld::moveObstacle(size_t k, double x_m, double y_m, double vx_mps, double vy_mps) {
  const MovingGeom& m = moving_.at(k);
  dBodySetPosition(m.body, x_m, y_m, m.z);
  dBodySetLinearVel(m.body, vx_mps, vy_mps, 0.0);
}

void UavWorld::clearMoving() {
  for (const MovingGeom& m : moving_) {
    dGeomDestroy(m.geom);
    dBodyDestroy(m.body);
  }
  moving_.clear();
}

void UavWorld::resetUav(double x_m, double y_m, double yaw_rad) {
  dBodySetPosition(body_, x_m, y_m, 0);
  dMatrix3 R;
  dRFromAxisAndAngle(R, 0, 0, 1, yaw_rad);
  dBodySetRotation(body_, R);
  dBodySetLinearVel(body_, 0, 0, 0);
  dBodySetAngularVel(body_, 0, 0, 0);
  dBodySetForce(body_, 0, 0, 0);
  dBodySetTorque(body_, 0, 0, 0);
  v_ = 0.0;
  push_along_ = 0.0;
}

bool UavWorld::step(double v_cmd, double w_cmd) {
  advance(v_cmd, w_cmd, 0.0, 0.0);
  return contact();
}

void UavWorld::advance(double v_cmd, double w_cmd, double push_x_mps, double push_y_mps) {
  initOde();
  const UavState s = state();
  // The loop tracks its own forward speed: the realised one less the push it did not command.
  const double v = track(config_, s.v_mps - push_along_, v_cmd, config_.v_max_mps,
                         config_.accel_max_mps2 * config_.dt_s);
  const double w = track(config_, s.w_radps, w_cmd, config_.w_max_radps,
                         config_.yaw_accel_max_radps2 * config_.dt_s);
  // Non-holonomic: velocity along the heading at the start of the step, no side slip but the
  // push's. (Without one, exactly today's arithmetic: adding +0 would turn a -0 into +0.)
  const double c = std::cos(s.yaw_rad), sn = std::sin(s.yaw_rad);
  const bool pushed = push_x_mps != 0.0 || push_y_mps != 0.0;
  dJointSetPlane2DXParam(plane_, dParamVel, pushed ? v * c + push_x_mps : v * c);
  dJointSetPlane2DYParam(plane_, dParamVel, pushed ? v * sn + push_y_mps : v * sn);
  dJointSetPlane2DAngleParam(plane_, dParamVel, w);
  dWorldStep(world_, config_.dt_s);
  // The realised forward speed: the body's velocity along the heading it was commanded along.
  const dReal* lv = dBodyGetLinearVel(body_);
  v_ = lv[0] * c + lv[1] * sn;
  push_along_ = pushed ? push_x_mps * c + push_y_mps * sn : 0.0;
}

bool UavWorld::contact() const {
  initOde();
  ContactQuery q;
  dSpaceCollide2(uav_geom_, reinterpret_cast<dGeomID>(space_), &q, &contactCallback);
  return q.hit;
}

UavState UavWorld::state() const {
  const dReal* p = dBodyGetPosition(body_);
  const dReal* q = dBodyGetQuaternion(body_);  // (w, x, y, z); rotation about z only
  UavState s;
  s.x_m = p[0];
  s.y_m = p[1];
  s.yaw_rad = wrapAngle(2.0 * std::atan2(q[3], q[0]));
  s.v_mps = v_;
  s.w_radps = dBodyGetAngularVel(body_)[2];
  return s;
}

double UavWorld::castRay(double ox, double oy, double oz, double dx, double dy, double dz,
                         double max_length_m) const {
  initOde();
  dGeomID ray = dCreateRay(nullptr, max_length_m);
  dGeomRaySet(ray, ox, oy, oz - config_.altitude_m, dx, dy, dz);
  dGeomRaySetClosestHit(ray, 1);
  RayQuery q{std::numeric_limits<double>::infinity()};
  dSpaceCollide2(ray, reinterpret_cast<dGeomID>(space_), &q, &rayCallback);
  dGeomDestroy(ray);
  return q.best;
}

}  // namespace uav_fusion_nav
