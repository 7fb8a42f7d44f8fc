// Python bindings over the core simulator: `import uav_fusion_nav_sim`. The batch simulator writes
// straight into numpy arrays that this module owns and hands out as views (no copies per step);
// the GIL is released while stepping.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "uav_fusion_nav/core/batch_simulator.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/decider.h"
#include "uav_fusion_nav/core/episode_summary.h"
#include "uav_fusion_nav/core/oracle_planner.h"
#include "uav_fusion_nav/core/scenario.h"
#include "uav_fusion_nav/core/simulator.h"
#include "uav_fusion_nav/core/torch_model.h"
#include "uav_fusion_nav/core/yaml_reader.h"

namespace py = pybind11;
using namespace uav_fusion_nav;

namespace {

template <typename T>
py::array_t<T> zeros(std::vector<py::ssize_t> shape) {
  py::array_t<T> a(shape);
  std::fill(a.mutable_data(), a.mutable_data() + a.size(), T{});
  return a;
}

py::dict obstacleDict(const Obstacle& o) {
  py::dict d;
  d["shape"] = shapeName(o.shape);
  d["x_m"] = o.x_m;
  d["y_m"] = o.y_m;
  d["radius_m"] = o.radius_m;
  d["size_x_m"] = o.size_x_m;
  d["size_y_m"] = o.size_y_m;
  d["yaw_rad"] = o.yaw_rad;
  d["height_m"] = o.height_m;
  return d;
}

py::dict episodeDict(const Episode& e) {
  py::dict d;
  py::list obs;
  for (const auto& o : e.obstacles) obs.append(obstacleDict(o));
  d["obstacles"] = obs;
  py::list moving;
  for (const ObstacleMotion& m : e.motions) {
    py::dict o = obstacleDict(e.moving_obstacles[m.obstacle()]);
    o["motion"] = m.kind() == ObstacleMotion::Kind::kShuttle ? "shuttle" : "waypoints";
    o["max_speed_mps"] = m.maxSpeed();
    moving.append(o);
  }
  d["moving_obstacles"] = moving;  // where each stands at t = 0
  d["start"] = py::make_tuple(e.start_x_m, e.start_y_m, e.start_yaw_rad);
  d["goal"] = py::make_tuple(e.goal_x_m, e.goal_y_m);
  d["seed"] = e.seed;
  d["index"] = e.index;
  d["arena"] = py::make_tuple(e.arena.x_min, e.arena.x_max, e.arena.y_min, e.arena.y_max);
  d["family"] = e.family;
  d["tries"] = e.tries;
  d["feasible"] = e.feasible;
  d["planned_path_m"] = e.planned_path_m;
  return d;
}

py::dict termsDict(const RewardBreakdown& t) {
  py::dict d;
  for (int i = 0; i < RewardBreakdown::kCount; ++i) d[RewardBreakdown::name(i)] = t[i];
  return d;
}

/// Owns the numpy arrays the batch simulator writes into.
class PyBatch {
 public:
  PyBatch(const SimConfig& config, const Scenario& scenario, int num_envs, int num_threads)
      : sim_(config, scenario, num_envs, num_threads) {
    const py::ssize_t n = num_envs;
    const py::ssize_t f = config.depth.frames, h = config.depth.out_height,
                      w = config.depth.out_width;
    const py::ssize_t l = config.lidarSize();  // lidar_frames scans, oldest first
    depth = zeros<float>({n, f, h, w});
    lidar = zeros<float>({n, l});
    state = zeros<float>({n, config.stateSize()});
    reward = zeros<float>({n});
    terms = zeros<float>({n, RewardBreakdown::kCount});
    terminated = zeros<bool>({n});
    truncated = zeros<bool>({n});
    outcome = zeros<uint8_t>({n});
    final_depth = zeros<float>({n, f, h, w});
    final_lidar = zeros<float>({n, l});
    final_state = zeros<float>({n, config.stateSize()});
    steps = zeros<int32_t>({n});
    episode_return = zeros<float>({n});
    episode_index = zeros<uint64_t>({n});
    static_assert(sizeof(bool) == sizeof(uint8_t), "bool arrays are written as bytes");
    BatchBuffers b;
    b.depth = depth.mutable_data();
    b.lidar = lidar.mutable_data();
    b.state = state.mutable_data();
    b.reward = reward.mutable_data();
    b.terms = terms.mutable_data();
    b.terminated = reinterpret_cast<uint8_t*>(terminated.mutable_data());
    b.truncated = reinterpret_cast<uint8_t*>(truncated.mutable_data());
    b.outcome = outcome.mutable_data();
    b.final_depth = final_depth.mutable_data();
    b.final_lidar = final_lidar.mutable_data();
    b.final_state = final_state.mutable_data();
    b.steps = steps.mutable_data();
    b.episode_return = episode_return.mutable_data();
    b.episode_index = episode_index.mutable_data();
    sim_.bind(b);
  }

  void reset(uint64_t seed) {
    py::gil_scoped_release release;
    sim_.reset(seed);
  }

  void step(py::array_t<float, py::array::c_style | py::array::forcecast> actions) {
    if (actions.ndim() != 2 || actions.shape(0) != sim_.numEnvs() || actions.shape(1) != 2) {
      throw std::invalid_argument("actions must have shape (" + std::to_string(sim_.numEnvs()) +
                                  ", 2): (v m/s, w rad/s) per env");
    }
    const float* a = actions.data();
    py::gil_scoped_release release;
    sim_.step(a);
  }

  BatchSimulator sim_;
  py::array_t<float> depth, lidar, state, reward, terms, final_depth, final_lidar, final_state,
      episode_return;
  py::array_t<bool> terminated, truncated;
  py::array_t<uint8_t> outcome;
  py::array_t<int32_t> steps;
  py::array_t<uint64_t> episode_index;
};

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

/// The core Decider (makeDecider: "policy", "apf", "dwa"), the one the decision nodelets run, on
/// the env's normalised observations: decide() for one observation in m/s, act() for a batch in
/// the env's [-1, 1] actions (one decider per row, so that deciders with state stay apart).
class PyDecider {
 public:
  PyDecider(const std::string& kind, const SimConfig& sim, const std::string& planners,
            const std::string& model_dir, int num_threads) {
    spec_.kind = kind;
    spec_.sim = sim;
    spec_.model_dir = model_dir;
    spec_.torch.num_threads = num_threads;
    if (kind == "apf" || kind == "dwa") {
      if (planners.empty()) throw std::invalid_argument(kind + ": needs planners=<yaml file>");
      const YAML::Node root = loadYamlFile(planners);
      if (!root[kind]) throw ConfigError(kind, planners + ": no '" + kind + "' section");
      spec_.params = root[kind];
      spec_.params_source = planners;
    } else if (kind == "policy" && model_dir.empty()) {
      throw std::invalid_argument("policy: needs model_dir=<exported model directory>");
    }
    deciders_.push_back(makeDecider(spec_));
  }

  /// One observation (the env's arrays of one env) -> (v m/s, w rad/s).
  py::tuple decide(const FloatArray& lidar, const FloatArray& state, const py::object& depth,
                   const py::object& depth_features) {
    FloatArray d, f;
    const Observation obs = observation(0, lidar, state, depth, depth_features, &d, &f, 1);
    VelocityCommand c;
    {
      py::gil_scoped_release release;
      c = deciders_[0]->decide(obs);
    }
    return py::make_tuple(c.v_mps, c.w_radps);
  }

  /// A batch of observations (lidar [B, lidar_size], state [B, state_size], depth [B, frames, H, W]
  /// or depth_features [B, feature_dim] for a policy that uses depth) -> actions [B, 2] in [-1, 1].
  py::array_t<float> act(const FloatArray& lidar, const FloatArray& state, const py::object& depth,
                         const py::object& depth_features) {
    if (lidar.ndim() != 2 || state.ndim() != 2 || state.shape(0) != lidar.shape(0)) {
      throw std::invalid_argument(
          "lidar [B, lidar_size] and state [B, state_size] with the same B");
    }
    const py::ssize_t n = lidar.shape(0);
    while (static_cast<py::ssize_t>(deciders_.size()) < n) deciders_.push_back(makeDecider(spec_));
    FloatArray d, f;
    py::array_t<float> out({n, py::ssize_t{2}});
    float* o = out.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i) {
      const Observation obs = observation(i, lidar, state, depth, depth_features, &d, &f, n);
      commandToAction(deciders_[i]->info().state, deciders_[i]->decide(obs), o + 2 * i);
    }
    return out;
  }

  const DeciderInfo& info() const { return deciders_[0]->info(); }
  std::string describe() const { return deciders_[0]->describe(); }

 private:
  /// Row `i` of `rows` observations (a single one when rows == 1 and the arrays have no batch
  /// axis), checked against the decider's layout; `d`, `f` keep the depth arrays alive.
  Observation observation(py::ssize_t i, const FloatArray& lidar, const FloatArray& state,
                          const py::object& depth, const py::object& depth_features, FloatArray* d,
                          FloatArray* f, py::ssize_t rows) const {
    const DeciderInfo& info = deciders_[0]->info();
    const size_t lidar_size = info.lidarSize();
    auto check = [rows](const FloatArray& a, size_t per_row, const std::string& what) {
      if (static_cast<size_t>(a.size()) != per_row * rows || (rows > 1 && a.shape(0) != rows)) {
        throw std::invalid_argument(what + " must hold " + std::to_string(per_row) +
                                    " floats per observation");
      }
    };
    check(lidar, lidar_size,
          "lidar (" + std::to_string(info.lidar_frames) + " scans of " +
              std::to_string(info.lidar.num_bins) + " bins)");
    const size_t state_size = info.state.size();
    check(state, state_size,
          "state (5 + 2 x " + std::to_string(info.state.track_lags.size()) + " track lags)");
    Observation obs;
    obs.lidar = lidar.data() + i * lidar_size;
    obs.state = state.data() + i * state_size;
    if (!depth_features.is_none()) {
      *f = depth_features.cast<FloatArray>();
      check(*f, info.feature_dim, "depth_features");
      obs.depth_features = f->data() + i * info.feature_dim;
    } else if (!depth.is_none()) {
      *d = depth.cast<FloatArray>();
      check(*d, info.depthSize(), "depth");
      obs.depth = d->data() + i * info.depthSize();
    }
    return obs;
  }

  DeciderSpec spec_;
  std::vector<std::unique_ptr<Decider>> deciders_;
};

}  // namespace

namespace {
/// The goal guide's settings as the sim config's observation.guide section spells them.
py::dict guideDict(const GoalGuideConfig& g) {
  py::dict d;
  d["enabled"] = g.enabled;
  for (const auto& [key, value] : fieldValues(kGoalGuideFields, g)) d[key] = value;
  return d;
}
}  // namespace

PYBIND11_MODULE(uav_fusion_nav_sim, m) {
  m.doc() = "uav_fusion_nav's C++ simulator (ODE world, ray-cast sensors, reward, observation)";
  py::register_exception<ConfigError>(m, "ConfigError", PyExc_ValueError);

  m.attr("REWARD_TERMS") = [] {
    std::vector<std::string> names;
    for (int i = 0; i < RewardBreakdown::kCount; ++i) names.emplace_back(RewardBreakdown::name(i));
    return names;
  }();
  m.attr("OUTCOMES") =
      std::vector<std::string>{"running", "success", "collision", "out_of_bounds", "timeout"};

  py::class_<SimConfig>(m, "SimConfig")
      .def_property_readonly("depth_shape",
                             [](const SimConfig& c) {
                               return py::make_tuple(c.depth.frames, c.depth.out_height,
                                                     c.depth.out_width);
                             })
      .def_property_readonly("lidar_size", &SimConfig::lidarSize,
                             "Floats of the LiDAR observation: lidar_frames x lidar_bins")
      .def_property_readonly(
          "lidar_bins", [](const SimConfig& c) { return c.lidar_bins.num_bins; },
          "Bins of one scan")
      .def_property_readonly(
          "lidar_frames", [](const SimConfig& c) { return c.lidar_frames; },
          "Scans in the LiDAR observation, oldest first (observation.lidar_frames)")
      .def_property_readonly("state_size", &SimConfig::stateSize,
                             "Floats of the state: 5 + 2 per track lag")
      .def_property_readonly(
          "track_lags", [](const SimConfig& c) { return c.track_lags; },
          "Decisions back of the state's track memory (observation.track_lags; empty: none)")
      .def_property_readonly(
          "guide", [](const SimConfig& c) { return guideDict(c.guide); },
          "The goal guide's settings (observation.guide; enabled False: the straight line)")
      .def_property_readonly("v_max_mps", [](const SimConfig& c) { return c.uav.v_max_mps; })
      .def_property_readonly("w_max_radps", [](const SimConfig& c) { return c.uav.w_max_radps; })
      .def_property_readonly("max_decisions",
                             [](const SimConfig& c) { return c.episode.max_decisions; })
      .def_property_readonly("decision_period_s",
                             [](const SimConfig& c) { return c.uav.decisionPeriod(); })
      .def_property_readonly("lidar_max_range_m",
                             [](const SimConfig& c) { return c.lidar_bins.max_range_m; })
      .def_property_readonly("depth_max_range_m",
                             [](const SimConfig& c) { return c.depth.max_range_m; })
      .def_property_readonly("distance_max_m", [](const SimConfig& c) { return c.distance_max_m; })
      .def_property_readonly(
          "camera_shape",
          [](const SimConfig& c) { return py::make_tuple(c.camera.height, c.camera.width); })
      .def(
          "manifest_sections",
          [](const SimConfig& c) {
            return ModelManifest::sectionsJson(c.lidar_bins, c.lidar_frames, c.depth,
                                               c.stateNormalization(), c.uav.decisionPeriod());
          },
          "The model manifest's observation and action_scaling sections for this config (JSON "
          "text; ModelManifest::sectionsJson, what the C++ manifest reader reads back)")
      .def(
          "model_mismatches",
          [](const SimConfig& c, const std::string& manifest_path) {
            return ModelManifest::load(manifest_path)
                .mismatches(c.lidar_bins, c.depth, c.stateNormalization(), c.uav.decisionPeriod());
          },
          py::arg("manifest_path"),
          "Where this config's vehicle cannot give the model of manifest_path the observation it "
          "was trained on (ModelManifest::mismatches, the policy nodelet's start-up check): one "
          "'field: model X, running Y' per difference; empty when they agree. The LiDAR frames, "
          "track lags and goal guide are the model's (model_observation). Raises on an unreadable "
          "manifest.");
  m.def(
      "model_observation",
      [](const std::string& manifest_path) {
        const ModelManifest mm = ModelManifest::load(manifest_path);
        py::dict d;
        d["lidar_frames"] = mm.lidar_frames;
        d["track_lags"] = mm.state.track_lags;
        d["guide"] = guideDict(mm.state.guide);
        return d;
      },
      py::arg("manifest_path"),
      "The observation memory a model was trained with, as the sim config's observation "
      "section spells it ({'lidar_frames': K, 'track_lags': [...], 'guide': {...}}; a manifest "
      "from before one reads 1, [] or the guide disabled): what a simulator must be configured "
      "with to build its "
      "observation, and what the decision nodelets build from the manifest.");
  m.def("load_sim_config", &loadSimConfig, py::arg("path"), "Loads and validates config/sim.yaml");
  m.def(
      "parse_sim_config",
      [](const std::string& text) { return parseSimConfig(YAML::Load(text), "<string>"); },
      py::arg("yaml_text"), "Parses a sim config from YAML text (missing keys keep defaults)");

  py::class_<Scenario>(m, "Scenario")
      .def_readonly("name", &Scenario::name)
      .def_readonly("source", &Scenario::source)
      .def_property_readonly("arena",
                             [](const Scenario& s) {
                               return py::make_tuple(s.arena.x_min, s.arena.x_max, s.arena.y_min,
                                                     s.arena.y_max);
                             })
      .def_property_readonly("fixed_obstacles", [](const Scenario& s) {
        py::list l;
        for (const auto& o : s.obstacles) l.append(obstacleDict(o));
        return l;
      });
  m.def("load_scenario", &loadScenario, py::arg("path"), "Loads and validates a scenario file");
  m.def(
      "generate_episode",
      [](const Scenario& s, uint64_t seed, uint64_t index) {
        return episodeDict(generateEpisode(s, seed, index));
      },
      py::arg("scenario"), py::arg("seed"), py::arg("index"));
  m.def(
      "read_episode_summary",
      [](const std::string& line, const std::string& source) {
        nlohmann::json j;
        try {
          j = nlohmann::json::parse(line);
        } catch (const nlohmann::json::exception& e) {
          throw ConfigError(source, std::string("not JSON: ") + e.what());
        }
        const EpisodeSummary e = EpisodeSummary::fromJson(j, source);
        py::dict d;
        d["scenario"] = e.scenario;
        d["seed"] = e.seed;
        d["episode_index"] = e.episode_index;
        d["outcome"] = outcomeName(e.outcome);
        d["steps"] = e.steps;
        d["return"] = e.episode_return;
        d["path_length_m"] = e.path_length_m;
        d["final_distance_m"] = e.final_distance_m;
        d["sim_time_s"] = e.sim_time_s;
        d["min_clearance_m"] = e.min_clearance_m;
        d["terms"] = termsDict(e.terms_sum);
        return d;
      },
      py::arg("line"), py::arg("source") = "episode summary",
      "One line of the sim's episode log (EpisodeSummary, the core's schema) as a dict of its "
      "fields; ConfigError (ValueError) naming `source` and the field when one is missing or "
      "mistyped. Fields a writer added beside the schema are not returned.");

  py::class_<Simulator>(m, "Simulator")
      .def(py::init<const SimConfig&, const Scenario&>(), py::arg("config"), py::arg("scenario"))
      .def(
          "reset",
          [](Simulator& s, uint64_t seed, uint64_t index) {
            py::gil_scoped_release release;
            s.reset(seed, index);
          },
          py::arg("seed"), py::arg("index"))
      .def(
          "step",
          [](Simulator& s, double v, double w) {
            StepResult r;
            {
              py::gil_scoped_release release;
              r = s.step(v, w);
            }
            py::dict d;
            d["outcome"] = static_cast<int>(r.outcome);
            d["reward"] = r.reward;
            d["terms"] = termsDict(r.terms);
            d["terminated"] = r.terminated;
            d["truncated"] = r.truncated;
            return d;
          },
          py::arg("v_mps"), py::arg("w_radps"))
      .def("set_scenario", &Simulator::setScenario)
      .def("observation",
           [](const Simulator& s) {
             const auto& c = s.config();
             auto depth = zeros<float>({c.depth.frames, c.depth.out_height, c.depth.out_width});
             auto lidar = zeros<float>({c.lidarSize()});
             auto state = zeros<float>({c.stateSize()});
             s.observation(depth.mutable_data(), lidar.mutable_data(), state.mutable_data());
             py::dict d;
             d["depth"] = depth;
             d["lidar"] = lidar;
             d["state"] = state;
             return d;
           })
      .def(
          "lidar_points",
          [](const Simulator& s) {
            const auto& pts = s.lidarPoints();
            auto a = zeros<float>({static_cast<py::ssize_t>(pts.size()), 5});
            float* p = a.mutable_data();
            for (const auto& q : pts) {
              *p++ = q.x;
              *p++ = q.y;
              *p++ = q.z;
              *p++ = q.intensity;
              *p++ = q.ring;
            }
            return a;
          },
          "LiDAR points in the LiDAR frame: columns x, y, z, intensity, ring")
      .def(
          "depth_image",
          [](const Simulator& s) {
            const auto& c = s.config().camera;
            auto a = zeros<float>({c.height, c.width});
            std::copy(s.depthImage().begin(), s.depthImage().end(), a.mutable_data());
            return a;
          },
          "Depth image in metres (0 = invalid)")
      .def("lidar_bins_m", [](const Simulator& s) { return s.observationBuilder().binsM(); })
      .def(
          "uav_state",
          [](const Simulator& s) {
            const UavState u = s.uavState();
            return py::make_tuple(u.x_m, u.y_m, u.yaw_rad, u.v_mps, u.w_radps);
          },
          "(x m, y m, yaw rad, v m/s, w rad/s)")
      .def("episode", [](const Simulator& s) { return episodeDict(s.episode()); })
      .def(
          "odometry_state",
          [](const Simulator& s) {
            const UavState u = s.odometryState();
            return py::make_tuple(u.x_m, u.y_m, u.yaw_rad, u.v_mps, u.w_radps);
          },
          "(x m, y m, yaw rad, v m/s, w rad/s) as the stack's odometry reports it (the truth "
          "plus odometry drift)")
      .def(
          "world_obstacles",
          [](const Simulator& s) {
            py::list l;
            for (const auto& o : s.worldObstacles()) l.append(obstacleDict(o));
            return l;
          },
          "The obstacles as they stand now: the static layout, then the moving ones")
      .def(
          "moving_states",
          [](const Simulator& s) {
            const double t = s.episodeTime();
            auto a = zeros<double>({static_cast<py::ssize_t>(s.episode().motions.size()), 4});
            double* p = a.mutable_data();
            for (const ObstacleMotion& m : s.episode().motions) {
              const MotionState st = m.at(t);
              *p++ = st.x_m;
              *p++ = st.y_m;
              *p++ = st.vx_mps;
              *p++ = st.vy_mps;
            }
            return a;
          },
          "The moving obstacles' true states now: rows x m, y m, vx m/s, vy m/s")
      .def(
          "wind",
          [](const Simulator& s) {
            const WindProcess& w = s.wind();
            return py::make_tuple(w.windX(), w.windY(), w.driftX(), w.driftY());
          },
          "(wind x, wind y, push x, push y) in m/s: the wind and the velocity it adds")
      .def_property_readonly("episode_time_s", &Simulator::episodeTime)
      .def_property_readonly("clearance_m", &Simulator::clearance)
      .def_property_readonly("min_clearance_m", &Simulator::minClearance)
      .def_property_readonly("outcome",
                             [](const Simulator& s) { return static_cast<int>(s.outcome()); })
      .def_property_readonly("step_count", &Simulator::stepCount)
      .def_property_readonly("sim_time_s", &Simulator::simTime)
      .def_property_readonly("episode_return", &Simulator::episodeReturn)
      .def_property_readonly("path_length_m", &Simulator::pathLength)
      .def_property_readonly("distance_to_goal_m", &Simulator::distanceToGoal)
      .def_property_readonly("min_obstacle_range_m", &Simulator::minObstacleRange)
      .def_property_readonly("terms_sum",
                             [](const Simulator& s) { return termsDict(s.termsSum()); });

  py::class_<PyBatch>(m, "BatchSimulator")
      .def(py::init<const SimConfig&, const Scenario&, int, int>(), py::arg("config"),
           py::arg("scenario"), py::arg("num_envs"), py::arg("num_threads") = 1)
      .def("reset", &PyBatch::reset, py::arg("seed"))
      .def("step", &PyBatch::step, py::arg("actions"),
           "Steps every env; results land in the arrays below (views, overwritten each step)")
      .def_property_readonly("num_envs", [](PyBatch& b) { return b.sim_.numEnvs(); })
      .def_readonly("depth", &PyBatch::depth)
      .def_readonly("lidar", &PyBatch::lidar)
      .def_readonly("state", &PyBatch::state)
      .def_readonly("reward", &PyBatch::reward)
      .def_readonly("terms", &PyBatch::terms)
      .def_readonly("terminated", &PyBatch::terminated)
      .def_readonly("truncated", &PyBatch::truncated)
      .def_readonly("outcome", &PyBatch::outcome)
      .def_readonly("final_depth", &PyBatch::final_depth)
      .def_readonly("final_lidar", &PyBatch::final_lidar)
      .def_readonly("final_state", &PyBatch::final_state)
      .def_readonly("steps", &PyBatch::steps)
      .def_readonly("episode_return", &PyBatch::episode_return)
      .def_readonly("episode_index", &PyBatch::episode_index)
      .def(
          "env",
          [](PyBatch& b, int i) -> Simulator& {
            if (i < 0 || i >= b.sim_.numEnvs()) throw py::index_error("env index out of range");
            return b.sim_.env(i);
          },
          py::return_value_policy::reference_internal);

  py::class_<PyDecider>(m, "Decider",
                        "A decider of the C++ core (makeDecider): the policy, APF or DWA, as the "
                        "decision nodelets run it")
      .def(py::init<const std::string&, const SimConfig&, const std::string&, const std::string&,
                    int>(),
           py::arg("kind"), py::arg("sim_config"), py::arg("planners") = "",
           py::arg("model_dir") = "", py::arg("num_threads") = 1,
           "kind 'policy' (model_dir: an exported model directory; its manifest gives the "
           "observation and limits), 'apf' or 'dwa' (planners: a planners YAML file, "
           "config/planners.yaml; sim_config: the observation layout and UAV limits)")
      .def("decide", &PyDecider::decide, py::arg("lidar"), py::arg("state"),
           py::arg("depth") = py::none(), py::arg("depth_features") = py::none(),
           "One observation (the env's arrays of one env) -> (v m/s, w rad/s)")
      .def("act", &PyDecider::act, py::arg("lidar"), py::arg("state"),
           py::arg("depth") = py::none(), py::arg("depth_features") = py::none(),
           "Batches of observations [B, ...] -> actions [B, 2] in [-1, 1] (command / limits)")
      .def_property_readonly("kind", [](const PyDecider& d) { return d.info().kind; })
      .def_property_readonly("label", [](const PyDecider& d) { return d.info().label; })
      .def_property_readonly("lidar_size", [](const PyDecider& d) { return d.info().lidarSize(); })
      .def_property_readonly("state_size", [](const PyDecider& d) { return d.info().state.size(); })
      .def_property_readonly("uses_depth", [](const PyDecider& d) { return d.info().uses_depth; })
      .def("describe", &PyDecider::describe);

  py::class_<OraclePlanner>(m, "Oracle",
                            "The feasibility oracle: plans on the true layout, tracks the path")
      .def(py::init([](const SimConfig& c, const py::dict& params) {
             OracleConfig oc;
             for (const auto& [key, value] : params) {
               const std::string k = py::str(key);
               const double v = value.cast<double>();
               if (k == "margin_m")
                 oc.margin_m = v;
               else if (k == "preferred_clearance_m")
                 oc.preferred_clearance_m = v;
               else if (k == "clearance_weight")
                 oc.clearance_weight = v;
               else if (k == "resolution_m")
                 oc.resolution_m = v;
               else if (k == "boundary_margin_m")
                 oc.boundary_margin_m = v;
               else if (k == "lookahead_m")
                 oc.lookahead_m = v;
               else if (k == "heading_gain")
                 oc.heading_gain = v;
               else if (k == "stop_heading_rad")
                 oc.stop_heading_rad = v;
               else if (k == "horizon_s")
                 oc.horizon_s = v;
               else if (k == "dynamic_margin_m")
                 oc.dynamic_margin_m = v;
               else
                 throw ConfigError("oracle." + k, "unknown oracle parameter");
             }
             return OraclePlanner(c, oc);
           }),
           py::arg("sim_config"), py::arg("params") = py::dict(),
           "params: OracleConfig fields by name (oracle_planner.h), e.g. {'lookahead_m': 1.0}")
      .def(
          "reset", [](OraclePlanner& o, const Simulator& sim) { return o.reset(sim.episode()); },
          py::arg("simulator"), "Plans the simulator's current episode; False if no path exists")
      .def(
          "act",
          [](OraclePlanner& o, const Simulator& sim) {
            float a[2];
            commandToAction(sim.config().stateNormalization(),
                            o.command(sim.uavState(), sim.episodeTime()), a);
            return py::make_tuple(a[0], a[1]);
          },
          py::arg("simulator"), "The action in [-1, 1] for the simulator's current state")
      .def_property_readonly("found", [](const OraclePlanner& o) { return o.path().found; })
      .def_property_readonly("path_length_m",
                             [](const OraclePlanner& o) { return o.path().length_m; })
      .def_property_readonly("min_clearance_m",
                             [](const OraclePlanner& o) { return o.path().min_clearance_m; })
      .def_property_readonly("waypoints", [](const OraclePlanner& o) {
        py::list l;
        for (const auto& p : o.path().waypoints) l.append(py::make_tuple(p.x, p.y));
        return l;
      });
}
