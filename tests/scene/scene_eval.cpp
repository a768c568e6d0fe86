// The proof of issue 10 (scene/README.md, "Proof"): on generated sessions
// (scene/eval/make_sessions.py) it runs TargetInference on every frame and
// the Retargeter with the built-in model twice, once on the true targets and
// once on the inferred ones, and measures at the completion states (the
// first frame of each Hold): inferred object and action against the truth,
// lead time and stability, false switches while idle or holding, and the
// avatar's HE / VE / PE with either targets.
//
// usage: scene_eval MANIFEST.json [--check] [--glide=N] [--eye=center|right|left] [--avatar-bound=X]
//                   [--oracle-delay=S] [--set=name=value ...] [--motions-csv=FILE]
// --check: exit 1 when a threshold fails; --glide: the TargetTransition frames
// of the run on inferred targets (default: the engine's, as for the true targets).
// --motions-csv: one row per completion state, the avatar's error differences
// (inferred minus true) beside what the inference did in that motion (frames
// holding the previous target, a wrong object, the true one; switches; how
// late the true target came), to find where the differences come from.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/retargeter.hpp"
#include "io/file_io.hpp"
#include "scene/room_json.hpp"
#include "scene/target_inference.hpp"
#include "weights/default_model.hpp"

namespace {

using deixis::scene::InferredTarget;
using deixis::scene::Room;
using deixis::scene::TargetInference;
using Eigen::Vector3f;

struct Frame {
  double time = 0.0;
  deixis::TrackingSample_world user;
  Vector3f user_target = Vector3f::Zero(), avatar_target = Vector3f::Zero();
  std::string state, true_object, true_action;
};

bool read_session(const std::string& path, std::vector<Frame>& out, std::string& error) {
  std::string text;
  const deixis::Status s = deixis::read_file(path, text, std::size_t(256) << 20);
  if (!s) {
    error = s.message();
    return false;
  }
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) names.push_back(c);
  }
  const auto col = [&](const char* n) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) return static_cast<int>(i);
    return -1;
  };
  const char* required[] = {"time", "head_px", "head_qw", "hand_px", "hand_qw", "tip_px", "user_target_x",
                            "avatar_target_x", "state", "true_object", "true_action"};
  for (const char* r : required)
    if (col(r) < 0) {
      error = path + ": no column '" + r + "'";
      return false;
    }
  const int t = col("time"), h = col("head_px"), w = col("hand_px"), tip = col("tip_px"), ut = col("user_target_x"),
            at = col("avatar_target_x"), st = col("state"), to = col("true_object"), ta = col("true_action");
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = line.find(',', start);
      f.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (f.size() != names.size()) {
      error = path + ":" + std::to_string(line_no) + ": " + std::to_string(f.size()) + " fields, header has " +
              std::to_string(names.size());
      return false;
    }
    const auto num = [&](int c) { return std::strtof(f[static_cast<std::size_t>(c)].c_str(), nullptr); };
    Frame fr;
    fr.time = std::strtod(f[static_cast<std::size_t>(t)].c_str(), nullptr);
    fr.user.head_position = Vector3f(num(h), num(h + 1), num(h + 2));
    fr.user.head_rotation = Eigen::Quaternionf(num(h + 6), num(h + 3), num(h + 4), num(h + 5)).normalized();
    fr.user.hand_position = Vector3f(num(w), num(w + 1), num(w + 2));
    fr.user.hand_rotation = Eigen::Quaternionf(num(w + 6), num(w + 3), num(w + 4), num(w + 5)).normalized();
    fr.user.fingertip_position = Vector3f(num(tip), num(tip + 1), num(tip + 2));
    fr.user_target = Vector3f(num(ut), num(ut + 1), num(ut + 2));
    fr.avatar_target = Vector3f(num(at), num(at + 1), num(at + 2));
    fr.state = f[static_cast<std::size_t>(st)];
    fr.true_object = f[static_cast<std::size_t>(to)];
    fr.true_action = f[static_cast<std::size_t>(ta)];
    out.push_back(std::move(fr));
  }
  return true;
}

double angle_deg(Vector3f a, Vector3f b) {
  if (a.norm() < 1e-9f || b.norm() < 1e-9f) return 0.0;
  return std::acos(std::clamp(double(a.normalized().dot(b.normalized())), -1.0, 1.0)) * 180.0 / M_PI;
}

struct ErrorSums {
  double he = 0, ve = 0, pe = 0;
  int pointing = 0, touching = 0;
  // In the avatar's root frame, like weights/training/metrics.py.
  void add(const deixis::AvatarEffectors& e, const deixis::RootFrame& root, const Vector3f& target_world, bool touching_truth) {
    const Vector3f head = root.point_to_root(e.head_position_world);
    const Vector3f tip = root.point_to_root(e.fingertip_position_world);
    const Vector3f target_root = root.point_to_root(target_world);
    if (touching_truth) {
      pe += 100.0 * (tip - target_root).norm();
      ++touching;
    } else {
      const Vector3f ray = tip - head;
      const Vector3f want = target_root - head;
      he += angle_deg(Vector3f(ray.x(), 0, ray.z()), Vector3f(want.x(), 0, want.z()));
      ve += angle_deg(Vector3f(0, ray.y(), ray.z()), Vector3f(0, want.y(), want.z()));
      ++pointing;
    }
  }
  double HE() const { return pointing ? he / pointing : 0; }
  double VE() const { return pointing ? ve / pointing : 0; }
  double PE() const { return touching ? pe / touching : 0; }
};

struct Totals {
  int completions = 0, object_right = 0, action_right = 0;
  int motions = 0, stable_03 = 0;
  std::vector<double> leads;
  int already_held = 0;
  int false_switches = 0, switches = 0;
  double idle_hold_seconds = 0, seconds = 0;
  ErrorSums with_truth, with_inferred;
  std::vector<std::string> misses;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: scene_eval MANIFEST.json [--check]\n");
    return 2;
  }
  bool check = false;
  int glide = -1;
  double avatar_bound = 0.5;  // |HE, VE difference| in degrees, |PE difference| in cm (issue 10: 0.5)
  std::vector<std::string> overrides;  // --set=name=value for tuning the InferenceSettings
  std::string motions_csv;
  // --oracle-delay=S: replace the inference by the true target given S seconds
  // after the motion's Gaze (or Transition) starts: what a perfect but late
  // inference would give.
  double oracle_delay = -1.0;  // the inferred run's TargetTransition frames (-1: the default, as for the true targets)
  // The generated takes complete a pointing on the ray from the eyes'
  // midpoint (weights/training/generator.py), so their people are measured
  // with Eye::center; --eye right shows what a wrong eye setting costs.
  deixis::scene::Eye eye = deixis::scene::Eye::center;
  for (int a = 2; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--check") check = true;
    else if (arg.rfind("--avatar-bound=", 0) == 0) avatar_bound = std::atof(arg.c_str() + 15);
    else if (arg.rfind("--set=", 0) == 0) overrides.push_back(arg.substr(6));
    else if (arg.rfind("--motions-csv=", 0) == 0) motions_csv = arg.substr(14);
    else if (arg.rfind("--oracle-delay=", 0) == 0) oracle_delay = std::atof(arg.c_str() + 15);
    else if (arg.rfind("--glide=", 0) == 0) glide = std::atoi(arg.c_str() + 8);
    else if (arg == "--eye=right") eye = deixis::scene::Eye::right;
    else if (arg == "--eye=left") eye = deixis::scene::Eye::left;
    else if (arg == "--eye=center") eye = deixis::scene::Eye::center;
    else {
      std::fprintf(stderr, "unknown option %s\n", arg.c_str());
      return 2;
    }
  }
  std::string manifest_text;
  if (const deixis::Status s = deixis::read_file(argv[1], manifest_text); !s) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return 2;
  }
  const nlohmann::json manifest = nlohmann::json::parse(manifest_text, nullptr, false);
  if (!manifest.is_array()) {
    std::fprintf(stderr, "%s: not a JSON array\n", argv[1]);
    return 2;
  }
  const auto model = deixis::weights::load_default_model();
  if (!model) {
    std::fprintf(stderr, "%s\n", model.error.c_str());
    return 2;
  }
  Totals T;
  // SCENE_EVAL_TRACE=session-003:35:37 prints every frame of that stretch.
  const char* trace = std::getenv("SCENE_EVAL_TRACE");
  std::string trace_session;
  double trace_t0 = 0, trace_t1 = 0;
  if (trace) {
    std::string t = trace;
    const auto a = t.find(':'), b = t.rfind(':');
    trace_session = t.substr(0, a);
    trace_t0 = std::atof(t.substr(a + 1, b - a - 1).c_str());
    trace_t1 = std::atof(t.substr(b + 1).c_str());
  }
  int n_objects_min = 1000, n_objects_max = 0, close_pairs = 0;
  FILE* motions_out = nullptr;
  if (!motions_csv.empty()) {
    motions_out = std::fopen(motions_csv.c_str(), "w");
    if (!motions_out) {
      std::fprintf(stderr, "%s: cannot write\n", motions_csv.c_str());
      return 2;
    }
    // frames_*: from the motion's start (Gaze or Transition) to the completion.
    std::fprintf(motions_out,
                 "session,time,action,two_target,dHE,dVE,dPE,motion_s,frames_previous,frames_wrong,frames_true,"
                 "switches,lead_s,true_held_s,wrong_objects_before,right,pattern\n");
  }
  for (const auto& entry : manifest) {
    const std::string session = entry.at("session").get<std::string>();
    const auto user_room = deixis::scene::load_room(entry.at("user_room").get<std::string>());
    const auto avatar_room = deixis::scene::load_room(entry.at("avatar_room").get<std::string>());
    if (!user_room || !avatar_room) {
      std::fprintf(stderr, "%s\n", (!user_room ? user_room.status : avatar_room.status).message().c_str());
      return 2;
    }
    std::vector<Frame> frames;
    std::string error;
    if (!read_session(session, frames, error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 2;
    }
    const int n_obj = static_cast<int>(user_room.value.objects.size());
    n_objects_min = std::min(n_objects_min, n_obj);
    n_objects_max = std::max(n_objects_max, n_obj);
    {
      const Vector3f eye = user_room.value.placement_world.origin_world;
      for (int i = 0; i < n_obj; ++i)
        for (int j = i + 1; j < n_obj; ++j)
          if (angle_deg(user_room.value.objects[i].position_world - eye, user_room.value.objects[j].position_world - eye) <= 10.0)
            ++close_pairs;
    }
    const float scale = deixis::scale_from_height(entry.at("height_m").get<float>());
    deixis::scene::InferenceSettings settings;
    settings.user_scale = scale;
    settings.dominant_eye = eye;
    for (const std::string& o : overrides) {
      const auto eq = o.find('=');
      const std::string name = o.substr(0, eq);
      const float v = std::strtof(o.c_str() + eq + 1, nullptr);
      if (name == "lookahead_stops") {
        settings.lookahead_stops = v != 0.0f;
        continue;
      }
      float* field = name == "switch_probability" ? &settings.switch_probability
                     : name == "switch_margin" ? &settings.switch_margin
                     : name == "dwell_s" ? &settings.dwell_s
                     : name == "hold_switch_probability" ? &settings.hold_switch_probability
                     : name == "hold_dwell_s" ? &settings.hold_dwell_s
                     : name == "ray_sigma_deg" ? &settings.ray_sigma_deg
                     : name == "ray_sigma_per_speed" ? &settings.ray_sigma_per_speed
                     : name == "heading_sigma_deg" ? &settings.heading_sigma_deg
                     : name == "heading_floor_m" ? &settings.heading_floor_m
                     : name == "head_sigma_deg" ? &settings.head_sigma_deg
                     : name == "lookahead_s" ? &settings.lookahead_s
                     : name == "evidence_time_constant_s" ? &settings.evidence_time_constant_s
                     : name == "still_speed_mps" ? &settings.still_speed_mps
                     : name == "settle_s" ? &settings.settle_s
                     : name == "velocity_time_constant_s" ? &settings.velocity_time_constant_s
                     : name == "head_share_yaw" ? &settings.head_share_yaw
                     : name == "head_share_pitch" ? &settings.head_share_pitch
                     : name == "reach_near_m" ? &settings.reach_near_m
                     : name == "reach_far_m" ? &settings.reach_far_m
                     : name == "touch_depth_sigma_m" ? &settings.touch_depth_sigma_m
                     : name == "retract_rate_deg_s" ? &settings.retract_rate_deg_s
                     : name == "head_lookahead_s" ? &settings.head_lookahead_s
                     : name == "idle_elevation_deg" ? &settings.idle_elevation_deg
                     : name == "head_share_spread" ? &settings.head_share_spread
                     : name == "contact_distance_m" ? &settings.contact_distance_m
                     : nullptr;
      if (!field) {
        std::fprintf(stderr, "unknown setting %s\n", name.c_str());
        return 2;
      }
      *field = v;
    }
    TargetInference inference;
    if (const deixis::Status s = inference.configure(settings, user_room.value, avatar_room.value); !s) {
      std::fprintf(stderr, "%s\n", s.message().c_str());
      return 2;
    }
    deixis::RetargeterConfig config;
    config.user_root_world = user_room.value.placement_world;
    config.avatar_root_world = avatar_room.value.placement_world;
    config.user_scale = config.avatar_scale = scale;
    deixis::RetargeterConfig inferred_config = config;
    if (glide >= 0) inferred_config.target_transition.transition_frames = glide;
    deixis::Retargeter truth(model.model, config), inferred(model.model, inferred_config);
    std::vector<std::string> held(frames.size());
    std::vector<char> switched(frames.size(), 0);
    double oracle_start = -1.0;
    Vector3f oracle_user = Vector3f::Zero(), oracle_avatar = Vector3f::Zero();
    std::vector<std::string> action(frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const Frame& f = frames[k];
      deixis::Pose head;
      head.position = f.user.head_position;
      head.rotation = f.user.head_rotation;
      const InferredTarget& r = inference.update(f.time, head, f.user.fingertip_position);
      held[k] = r.user_object_id;
      if (trace && session.find(trace_session) != std::string::npos && f.time >= trace_t0 && f.time <= trace_t1) {
        std::printf("%7.3f %-10s %-9s true %-10s held %-10s conf %.2f |", f.time, f.state.c_str(),
                    deixis::scene::phase_name(r.phase), f.true_object.c_str(), r.user_object_id, r.confidence);
        for (int i = 0; i < n_obj; ++i) std::printf(" %s=%.2f", user_room.value.objects[i].id.c_str(), inference.probability(i));
        std::printf("\n");
      }
      action[k] = r.has_target ? (r.action == deixis::DeicticAction::touching ? "touching" : "pointing") : "";
      if (r.switched) {
        switched[k] = 1;
        ++T.switches;
        const bool idle_or_hold = f.state == "Idle" || f.state == "Hold";
        if (idle_or_hold && (f.state == "Idle" || held[k] != f.true_object)) ++T.false_switches;
      }
      if (f.state == "Idle" || f.state == "Hold") T.idle_hold_seconds += 1.0 / 30.0;
      T.seconds += 1.0 / 30.0;
      truth.step(f.user, f.user_target, f.avatar_target);
      if (oracle_delay >= 0.0) {
        // The motion's start: Gaze after Idle, or Transition.
        if ((f.state == "Gaze" || f.state == "Transition") && k > 0 && frames[k - 1].state != f.state) oracle_start = f.time;
        if (oracle_start >= 0.0 && f.time >= oracle_start + oracle_delay - 1e-6) {
          oracle_user = f.user_target;
          oracle_avatar = f.avatar_target;
          oracle_start = -1.0;
        }
        if (k == 0) {
          oracle_user = f.user_target;
          oracle_avatar = f.avatar_target;
        }
        inferred.step(f.user, oracle_user, oracle_avatar);
      } else {
        inferred.step(f.user, r.user_target_world, r.avatar_target_world);
      }
      const bool completion = f.state == "Hold" && k > 0 && frames[k - 1].state != "Hold";
      if (!completion) continue;
      ++T.completions;
      const bool right = held[k] == f.true_object;
      T.object_right += right;
      T.action_right += action[k] == f.true_action;
      if (!right && T.misses.size() < 12)
        T.misses.push_back(session + " t=" + std::to_string(f.time) + " true " + f.true_object + " inferred '" +
                           held[k] + "'");
      ErrorSums one_truth, one_inferred;
      one_truth.add(truth.effectors(), config.avatar_root_world, f.avatar_target, f.true_action == "touching");
      one_inferred.add(inferred.effectors(), config.avatar_root_world, f.avatar_target, f.true_action == "touching");
      T.with_truth.add(truth.effectors(), config.avatar_root_world, f.avatar_target, f.true_action == "touching");
      T.with_inferred.add(inferred.effectors(), config.avatar_root_world, f.avatar_target, f.true_action == "touching");
      std::size_t first_held = k;
      while (first_held > 0 && held[first_held - 1] == f.true_object) --first_held;
      if (std::getenv("SCENE_EVAL_WORST"))
        std::printf("worst %s t=%.2f %s d=%.3f held_for=%.2f\n", session.c_str(), f.time, f.true_action.c_str(),
                    f.true_action == "touching" ? one_inferred.PE() - one_truth.PE()
                                                : (one_inferred.HE() + one_inferred.VE() - one_truth.HE() - one_truth.VE()),
                    f.time - frames[first_held].time);
      // The motion: from its Gaze (or Transition) to this completion.
      std::size_t start = k;
      while (start > 0 && frames[start - 1].state != "Gaze" && frames[start - 1].state != "Transition") --start;
      if (start > 0) --start;
      while (start > 0 && frames[start - 1].state == frames[start].state) --start;
      ++T.motions;
      if (motions_out) {
        const std::string previous = held[start];
        int n_prev = 0, n_wrong = 0, n_true = 0, n_sw = 0, wrong_before = 0;
        for (std::size_t j = start + 1; j <= k; ++j) {
          n_sw += switched[j];
          if (held[j] == f.true_object) ++n_true;
          else if (held[j] == previous) ++n_prev;
          else ++n_wrong;
        }
        // Distinct wrong objects held before the true one (neighbour holds).
        std::string last_wrong;
        for (std::size_t j = start + 1; j <= k; ++j)
          if (held[j] != f.true_object && held[j] != previous && held[j] != last_wrong) {
            ++wrong_before;
            last_wrong = held[j];
          }
        // The held objects in order, run-length coded: P the previous
        // target, W a wrong one, T the true one; e.g. P12W4T20.
        std::string pattern;
        for (std::size_t j = start + 1; j <= k;) {
          std::size_t e = j;
          while (e <= k && held[e] == held[j]) ++e;
          pattern += held[j] == f.true_object ? 'T' : (held[j] == previous ? 'P' : 'W');
          pattern += std::to_string(e - j);
          j = e;
        }
        const bool touching = f.true_action == "touching";
        std::fprintf(motions_out, "%s,%.3f,%s,%d,%.4f,%.4f,%.4f,%.3f,%d,%d,%d,%d,%.3f,%.3f,%d,%d,%s\n", session.c_str(),
                     f.time, f.true_action.c_str(), frames[start].state == "Transition" ? 1 : 0,
                     touching ? 0.0 : one_inferred.HE() - one_truth.HE(), touching ? 0.0 : one_inferred.VE() - one_truth.VE(),
                     touching ? one_inferred.PE() - one_truth.PE() : 0.0, f.time - frames[start].time, n_prev, n_wrong,
                     n_true, n_sw, right ? frames[first_held].time - frames[start].time : -1.0,
                     right ? f.time - frames[first_held].time : 0.0, wrong_before, right ? 1 : 0, pattern.c_str());
      }
      if (!right) continue;
      std::size_t first = k;
      while (first > 0 && held[first - 1] == f.true_object) --first;
      const double lead = frames[first].time - frames[start].time;
      if (first <= start) ++T.already_held;
      T.leads.push_back(std::max(0.0, lead));
      if (f.time - frames[first].time >= 0.3 - 1e-6) ++T.stable_03;
    }
  }
  if (motions_out) std::fclose(motions_out);
  std::sort(T.leads.begin(), T.leads.end());
  const double median_lead = T.leads.empty() ? NAN : T.leads[T.leads.size() / 2];
  const double p_object = 100.0 * T.object_right / std::max(1, T.completions);
  const double p_action = 100.0 * T.action_right / std::max(1, T.completions);
  const double p_stable = 100.0 * T.stable_03 / std::max(1, T.motions);
  const double false_per_min = T.false_switches / std::max(1e-9, T.idle_hold_seconds / 60.0);
  const double dHE = T.with_inferred.HE() - T.with_truth.HE();
  const double dVE = T.with_inferred.VE() - T.with_truth.VE();
  const double dPE = T.with_inferred.PE() - T.with_truth.PE();
  std::printf("sessions %zu, %d to %d objects per room, %d pairs within 10 deg, %.1f min (%.1f idle or holding)\n",
              manifest.size(), n_objects_min, n_objects_max, close_pairs, T.seconds / 60.0, T.idle_hold_seconds / 60.0);
  std::printf("completion states %d: object right %.2f %%, action right %.2f %%\n", T.completions, p_object, p_action);
  std::printf("motions %d: median lead (Gaze start to holding the true target) %.3f s (%d already held); stable >= 0.3 s before completion %.1f %%\n",
              T.motions, median_lead, T.already_held, p_stable);
  std::printf("switches %d; false switches while idle or holding %d = %.2f per minute\n", T.switches, T.false_switches,
              false_per_min);
  std::printf("avatar, true targets:     HE %.3f deg, VE %.3f deg, PE %.3f cm (%d pointing, %d touching)\n",
              T.with_truth.HE(), T.with_truth.VE(), T.with_truth.PE(), T.with_truth.pointing, T.with_truth.touching);
  std::printf("avatar, inferred targets: HE %.3f deg, VE %.3f deg, PE %.3f cm; difference %+.3f deg, %+.3f deg, %+.3f cm\n",
              T.with_inferred.HE(), T.with_inferred.VE(), T.with_inferred.PE(), dHE, dVE, dPE);
  for (const auto& m : T.misses) std::printf("  miss: %s\n", m.c_str());
  bool ok = p_object >= 98.0 && p_action >= 99.0 && p_stable >= 90.0 && false_per_min <= 1.0 && std::abs(dHE) <= avatar_bound &&
            std::abs(dVE) <= avatar_bound && std::abs(dPE) <= avatar_bound && T.completions > 0;
  std::printf("%s (object >= 98 %%, action >= 99 %%, stable >= 90 %%, false switches <= 1 per minute, avatar differences within %.2f)\n",
              ok ? "all thresholds met" : "THRESHOLDS NOT MET", avatar_bound);
  return check && !ok ? 1 : 0;
}
