#include "uav_fusion_nav/core/sensors.h"

#include <cmath>
#include <string>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/ray_caster.h"

namespace uav_fusion_nav {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}  // namespace

void SensorMount::validate(const char* prefix) const {
  validateFields(kSensorMountFields, *this, prefix);
}

PointTransform PointTransform::fromQuaternion(double qx, double qy, double qz, double qw, double tx,
                                              double ty, double tz) {
  PointTransform p;
  // the rotation matrix of a unit quaternion (the identity's is exact)
  p.r[0] = 1 - 2 * (qy * qy + qz * qz);
  p.r[1] = 2 * (qx * qy - qz * qw);
  p.r[2] = 2 * (qx * qz + qy * qw);
  p.r[3] = 2 * (qx * qy + qz * qw);
  p.r[4] = 1 - 2 * (qx * qx + qz * qz);
  p.r[5] = 2 * (qy * qz - qx * qw);
  p.r[6] = 2 * (qx * qz - qy * qw);
  p.r[7] = 2 * (qy * qz + qx * qw);
  p.r[8] = 1 - 2 * (qx * qx + qy * qy);
  p.t[0] = tx;
  p.t[1] = ty;
  p.t[2] = tz;
  return p;
}

PointTransform PointTransform::fromMount(const SensorMount& m) {
  const double h = 0.5 * m.yaw_rad;
  return fromQuaternion(0, 0, std::sin(h), std::cos(h), m.x_m, m.y_m, m.z_m);
}

void PointTransform::apply(const float* in, size_t n, float* out) const {
  for (size_t i = 0; i < n; ++i, in += 3, out += 3) {
    const double x = in[0], y = in[1], z = in[2];
    for (int k = 0; k < 3; ++k) {
      out[k] = static_cast<float>(t[k] + r[3 * k] * x + r[3 * k + 1] * y + r[3 * k + 2] * z);
    }
  }
}

SensorPose sensorPose(const SensorMount& m, double x_m, double y_m, double z_m, double yaw_rad) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return {x_m + c * m.x_m - s * m.y_m, y_m + s * m.x_m + c * m.y_m, z_m + m.z_m,
          yaw_rad + m.yaw_rad};
}

void lidarXyz(const std::vector<LidarPoint>& points, const PointTransform& to,
              std::vector<float>* xyz) {
  xyz->resize(3 * points.size());
  float* out = xyz->data();
  for (const LidarPoint& p : points) {
    *out++ = p.x;
    *out++ = p.y;
    *out++ = p.z;
  }
  to.apply(xyz->data(), points.size(), xyz->data());
}

void lidarToWorld(const SensorPose& pose, const std::vector<LidarPoint>& points,
                  std::vector<float>* xyz) {
  lidarXyz(points, PointTransform::fromMount({pose.x_m, pose.y_m, pose.z_m, pose.yaw_rad}), xyz);
}

// ---------------------------------------------------------------------------------------------
void LidarConfig::validate() const {
  validateFields(kLidarIntFields, *this, "lidar.");
  validateFields(kLidarFields, *this, "lidar.");
  if (rings > 1 && elevation_max_deg == elevation_min_deg) {
    throw ConfigError("lidar.elevation_max_deg", "must exceed elevation_min_deg when rings > 1");
  }
  mount.validate("lidar.mount.");
}

int LidarConfig::columns() const {
  return static_cast<int>(std::lround(360.0 / azimuth_resolution_deg));
}

Lidar::Lidar(const LidarConfig& config) : config_(config) {
  config_.validate();
  columns_ = config_.columns();
  az_.resize(columns_);
  cos_az_.resize(columns_);
  sin_az_.resize(columns_);
  local_cos_.resize(columns_);
  local_sin_.resize(columns_);
  for (int c = 0; c < columns_; ++c) {
    az_[c] = -M_PI + (c + 0.5) * 2.0 * M_PI / columns_;
    local_cos_[c] = std::cos(az_[c]);
    local_sin_[c] = std::sin(az_[c]);
  }
  slopes_.resize(config_.rings);
  inv_cos_el_.resize(config_.rings);
  for (int r = 0; r < config_.rings; ++r) {
    const double el =
        config_.rings == 1
            ? config_.elevation_min_deg
            : config_.elevation_min_deg +
                  r * (config_.elevation_max_deg - config_.elevation_min_deg) / (config_.rings - 1);
    slopes_[r] = std::tan(el * kDeg);
    inv_cos_el_[r] = 1.0 / std::cos(el * kDeg);
  }
  h_.resize(static_cast<size_t>(columns_) * config_.rings);
}

void Lidar::render(const std::vector<Obstacle>& obstacles, const SensorPose& pose, Rng& rng,
                   std::vector<LidarPoint>* out) {
  for (int c = 0; c < columns_; ++c) {
    cos_az_[c] = std::cos(pose.yaw_rad + az_[c]);
    sin_az_[c] = std::sin(pose.yaw_rad + az_[c]);
  }
  RayFan fan{columns_, config_.rings, cos_az_.data(), sin_az_.data(), slopes_.data(), false};
  castFan(obstacles, pose.x_m, pose.y_m, pose.z_m, fan, config_.range_max_m, h_.data());
  out->clear();
  out->reserve(h_.size());
  const bool noisy = config_.noisy(), drops = config_.dropout_prob > 0.0;
  for (int c = 0; c < columns_; ++c) {
    const double ca = local_cos_[c], sa = local_sin_[c];
    for (int r = 0; r < config_.rings; ++r) {
      const float h = h_[static_cast<size_t>(c) * config_.rings + r];
      if (!std::isfinite(h)) continue;
      double range = h * inv_cos_el_[r];
      if (noisy) range += config_.noiseStd(range) * rng.normal();
      if (drops && rng.uniform() < config_.dropout_prob) continue;
      if (range < config_.range_min_m || range > config_.range_max_m) continue;
      const double hh = range / inv_cos_el_[r];
      const bool ground = std::abs(pose.z_m + slopes_[r] * h) < 1e-3;
      out->push_back({static_cast<float>(hh * ca), static_cast<float>(hh * sa),
                      static_cast<float>(hh * slopes_[r]), ground ? 20.f : 100.f,
                      static_cast<uint16_t>(r)});
    }
  }
}

// ---------------------------------------------------------------------------------------------
void DepthCameraConfig::validate() const {
  validateFields(kDepthCameraIntFields, *this, "camera.");
  validateFields(kDepthCameraFields, *this, "camera.");
  mount.validate("camera.mount.");
}

double DepthCameraConfig::fx() const { return 0.5 * width / std::tan(0.5 * hfov_deg * kDeg); }
double DepthCameraConfig::fy() const { return 0.5 * height / std::tan(0.5 * vfov_deg * kDeg); }

DepthCamera::DepthCamera(const DepthCameraConfig& config) : config_(config) {
  config_.validate();
  const int w = config_.width, hgt = config_.height;
  const double fx = config_.fx(), fy = config_.fy(), cx = config_.cx(), cy = config_.cy();
  col_angle_.resize(w);
  cos_az_.resize(w);
  sin_az_.resize(w);
  depth_per_h_.resize(w);
  slopes_.resize(static_cast<size_t>(w) * hgt);
  for (int u = 0; u < w; ++u) {
    const double xn = (u + 0.5 - cx) / fx;         // optical x (right) per unit depth
    const double norm = std::sqrt(1.0 + xn * xn);  // horizontal distance per unit depth
    col_angle_[u] = -std::atan(xn);                // body-frame azimuth: right is negative
    depth_per_h_[u] = 1.0 / norm;
    for (int v = 0; v < hgt; ++v) {
      const double yn = (v + 0.5 - cy) / fy;  // optical y (down) per unit depth
      slopes_[static_cast<size_t>(u) * hgt + v] = -yn / norm;
    }
  }
  h_.resize(static_cast<size_t>(w) * hgt);
}

void DepthCamera::render(const std::vector<Obstacle>& obstacles, const SensorPose& pose, Rng& rng,
                         float* depth) {
  const int w = config_.width, hgt = config_.height;
  for (int u = 0; u < w; ++u) {
    cos_az_[u] = std::cos(pose.yaw_rad + col_angle_[u]);
    sin_az_[u] = std::sin(pose.yaw_rad + col_angle_[u]);
  }
  RayFan fan{w, hgt, cos_az_.data(), sin_az_.data(), slopes_.data(), true};
  // Depth <= range_max means horizontal distance <= range_max * norm; cast a little farther.
  castFan(obstacles, pose.x_m, pose.y_m, pose.z_m, fan, config_.range_max_m * 1.5, h_.data());
  const bool noisy = config_.noise_std_at_1m_m > 0.0;
  for (int u = 0; u < w; ++u) {
    for (int v = 0; v < hgt; ++v) {
      const float h = h_[static_cast<size_t>(u) * hgt + v];
      double z = std::isfinite(h) ? h * depth_per_h_[u] : 0.0;
      if (z > 0.0 && noisy) z += config_.noise_std_at_1m_m * z * z * rng.normal();
      if (z < config_.range_min_m || z > config_.range_max_m) z = 0.0;
      depth[static_cast<size_t>(v) * w + u] = static_cast<float>(z);
    }
  }
}

}  // namespace uav_fusion_nav
