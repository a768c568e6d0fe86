// The C API (deixis.h) over the Avatar pipeline. Every entry point checks
// its pointers, handle kinds and struct sizes, catches anything thrown at
// creation, and writes its message to a fixed per-thread buffer, so that no
// call after creation allocates.
#define DEIXIS_BUILDING_LIBRARY 1
#include "deixis.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <string>

#include "../pipeline/avatar.hpp"
#include "../pipeline/network_frame.hpp"
#include "../pipeline/convention_map.hpp"

namespace {

constexpr std::uint64_t kModelMagic = 0x4c45444f4d584944ull;   // "DIXMODEL"
constexpr std::uint64_t kAvatarMagic = 0x5241544156584944ull;  // "DIXAVTAR"
constexpr std::uint64_t kDeadMagic = 0x44414544ull;

thread_local char last_error[512] = "";

deixis_status fail(deixis_status s, const char* format, ...) {
  va_list args;
  va_start(args, format);
  std::vsnprintf(last_error, sizeof last_error, format, args);
  va_end(args);
  return s;
}
deixis_status ok(deixis_status s = DEIXIS_OK) {
  last_error[0] = '\0';
  return s;
}

}  // namespace

struct deixis_model {
  std::uint64_t magic = kModelMagic;
  std::shared_ptr<const deixis::ModelWeights> weights;
};

struct deixis_avatar {
  std::uint64_t magic = kAvatarMagic;
  std::unique_ptr<deixis::Avatar> avatar;
  deixis::AvatarPose pose;  // scratch for pose_at, taken at creation
};

namespace {

bool live(const deixis_model* m) { return m && m->magic == kModelMagic; }
bool live(const deixis_avatar* a) { return a && a->magic == kAvatarMagic && a->avatar; }

#define DEIXIS_CHECK_AVATAR(a, fn)                                                            \
  if (!(a)) return fail(DEIXIS_ERROR_NULL, fn ": avatar is NULL");                             \
  if (!live(a)) return fail(DEIXIS_ERROR_BAD_HANDLE, fn ": not a live deixis_avatar handle");

deixis_status from_status(deixis::AvatarStatus s, const char* fn) {
  using deixis::AvatarStatus;
  switch (s) {
    case AvatarStatus::ok: return ok();
    case AvatarStatus::source_held: return ok(DEIXIS_SOURCE_HELD);
    case AvatarStatus::no_pose_yet: return ok(DEIXIS_NO_POSE_YET);
    case AvatarStatus::rejected_non_finite:
      return fail(DEIXIS_ERROR_NON_FINITE, "%s: a NaN or infinity in the input; it was dropped", fn);
    case AvatarStatus::rejected_time:
      return fail(DEIXIS_ERROR_TIME, "%s: a sample not newer than its source's last one (or a non-finite time); dropped", fn);
    case AvatarStatus::rejected_bad_input:
      return fail(DEIXIS_ERROR_BAD_ROTATION, "%s: a rotation more than 1 %% off a unit quaternion; dropped", fn);
    case AvatarStatus::ik_failed: return fail(DEIXIS_ERROR_IK, "%s: the IK refused the frame; the last pose stands", fn);
  }
  return fail(DEIXIS_ERROR_INTERNAL, "%s: unknown status", fn);
}

deixis_status model_out(deixis::Result<std::shared_ptr<const deixis::ModelWeights>> r, deixis_model** out,
                        const char* fn) {
  if (!r) return fail(DEIXIS_ERROR_LOAD, "%s: %s", fn, r.status.message().c_str());
  auto* m = new (std::nothrow) deixis_model;
  if (!m) return fail(DEIXIS_ERROR_INTERNAL, "%s: out of memory", fn);
  m->weights = std::move(r.value);
  *out = m;
  return ok();
}

Eigen::Vector3f vec3(const float* v) { return Eigen::Vector3f(v[0], v[1], v[2]); }
Eigen::Quaternionf quat(const float* q) { return Eigen::Quaternionf(q[3], q[0], q[1], q[2]); }
void put3(float* dst, const Eigen::Vector3f& v) {
  for (int k = 0; k < 3; ++k) dst[k] = v(k);
}
void put4(float* dst, const Eigen::Quaternionf& q) {
  dst[0] = q.x();
  dst[1] = q.y();
  dst[2] = q.z();
  dst[3] = q.w();
}

deixis::TrackingInput tracking_input(const deixis_tracking& t) {
  deixis::TrackingInput in;
  in.has_head = t.has_head != 0;
  in.head_time_s = t.head_time_s;
  in.head_world = deixis::Pose{vec3(t.head_position), quat(t.head_rotation)};
  in.has_wrist = t.has_wrist != 0;
  in.wrist_time_s = t.wrist_time_s;
  in.wrist_world = deixis::Pose{vec3(t.wrist_position), quat(t.wrist_rotation)};
  in.has_fingertip = t.has_fingertip != 0;
  in.fingertip_time_s = t.fingertip_time_s;
  in.fingertip_world = vec3(t.fingertip_position);
  return in;
}

}  // namespace

extern "C" {

int32_t deixis_abi_version(void) { return DEIXIS_ABI_VERSION; }
const char* deixis_version(void) { return "0.2.0"; }
const char* deixis_last_error(void) { return last_error; }

deixis_status deixis_model_load_default(deixis_model** out) {
  if (!out) return fail(DEIXIS_ERROR_NULL, "deixis_model_load_default: out is NULL");
  try {
    deixis::Result<std::shared_ptr<const deixis::ModelWeights>> r;
    r.value = deixis::default_model();
    if (!r.value) r.status = deixis::Status::error("this build has no built-in weights");
    return model_out(std::move(r), out, "deixis_model_load_default");
  } catch (...) {
    return fail(DEIXIS_ERROR_INTERNAL, "deixis_model_load_default: out of memory");
  }
}

deixis_status deixis_model_load_file(const char* path, deixis_model** out) {
  if (!path || !out) return fail(DEIXIS_ERROR_NULL, "deixis_model_load_file: path or out is NULL");
  try {
    return model_out(deixis::load_model_file(path), out, "deixis_model_load_file");
  } catch (...) {
    return fail(DEIXIS_ERROR_INTERNAL, "deixis_model_load_file: out of memory");
  }
}

deixis_status deixis_model_load_memory(const void* data, size_t size, deixis_model** out) {
  if (!data || !out) return fail(DEIXIS_ERROR_NULL, "deixis_model_load_memory: data or out is NULL");
  try {
    return model_out(deixis::load_model_memory(data, size, "weights in memory"), out, "deixis_model_load_memory");
  } catch (...) {
    return fail(DEIXIS_ERROR_INTERNAL, "deixis_model_load_memory: out of memory");
  }
}

deixis_status deixis_model_release(deixis_model* model) {
  if (!model) return fail(DEIXIS_ERROR_NULL, "deixis_model_release: model is NULL");
  if (!live(model)) return fail(DEIXIS_ERROR_BAD_HANDLE, "deixis_model_release: not a live deixis_model handle");
  model->magic = kDeadMagic;
  delete model;
  return ok();
}

deixis_status deixis_avatar_settings_default(deixis_avatar_settings* s) {
  if (!s) return fail(DEIXIS_ERROR_NULL, "deixis_avatar_settings_default: settings is NULL");
  const deixis::AvatarSettings d;
  std::memset(s, 0, sizeof *s);
  s->struct_size = sizeof *s;
  s->convention = DEIXIS_CONVENTION_MODEL;
  s->user_height_m = d.user_height_m;
  s->avatar_height_m = d.avatar_height_m;
  s->user_hand = DEIXIS_HAND_RIGHT;
  s->mode = DEIXIS_MODE_AUTOMATIC;
  s->calibrate_user_root = d.calibrate_user_root ? 1 : 0;
  s->ik_solver = DEIXIS_IK_CCD;
  s->transition_frames = d.transition_frames;
  s->max_source_lag_s = static_cast<float>(d.max_source_lag_s);
  return ok();
}

deixis_status deixis_avatar_create(const deixis_model* model, const deixis_avatar_settings* s, deixis_avatar** out) {
  const char* fn = "deixis_avatar_create";
  if (!model || !s || !out) return fail(DEIXIS_ERROR_NULL, "%s: model, settings or out is NULL", fn);
  if (!live(model)) return fail(DEIXIS_ERROR_BAD_HANDLE, "%s: model is not a live deixis_model handle", fn);
  if (s->struct_size != sizeof(deixis_avatar_settings))
    return fail(DEIXIS_ERROR_STRUCT_SIZE, "%s: settings.struct_size is %u, this library's is %u", fn,
                static_cast<unsigned>(s->struct_size), static_cast<unsigned>(sizeof(deixis_avatar_settings)));
  deixis::AvatarSettings a;
  switch (s->convention) {
    case DEIXIS_CONVENTION_MODEL: a.convention = deixis::Convention::model; break;
    case DEIXIS_CONVENTION_OPENXR: a.convention = deixis::Convention::openxr; break;
    case DEIXIS_CONVENTION_UNREAL: a.convention = deixis::Convention::unreal; break;
    default: return fail(DEIXIS_ERROR_OUT_OF_RANGE, "%s: settings.convention %d is not 0, 1 or 2", fn, s->convention);
  }
  if (s->user_hand != DEIXIS_HAND_RIGHT && s->user_hand != DEIXIS_HAND_LEFT)
    return fail(DEIXIS_ERROR_OUT_OF_RANGE, "%s: settings.user_hand %d is not 0 (right) or 1 (left)", fn, s->user_hand);
  a.user_hand = s->user_hand == DEIXIS_HAND_LEFT ? deixis::Hand::left : deixis::Hand::right;
  switch (s->mode) {
    case DEIXIS_MODE_AUTOMATIC: a.mode = deixis::ActionMode::automatic; break;
    case DEIXIS_MODE_POINTING: a.mode = deixis::ActionMode::pointing; break;
    case DEIXIS_MODE_TOUCHING: a.mode = deixis::ActionMode::touching; break;
    default: return fail(DEIXIS_ERROR_OUT_OF_RANGE, "%s: settings.mode %d is not 0, 1 or 2", fn, s->mode);
  }
  if (s->ik_solver != DEIXIS_IK_CCD && s->ik_solver != DEIXIS_IK_FABRIK)
    return fail(DEIXIS_ERROR_OUT_OF_RANGE, "%s: settings.ik_solver %d is not 0 (ccd) or 1 (fabrik)", fn, s->ik_solver);
  a.ik_solver = s->ik_solver == DEIXIS_IK_FABRIK ? deixis::IkSolver::fabrik : deixis::IkSolver::ccd;
  if (s->calibrate_user_root != 0 && s->calibrate_user_root != 1)
    return fail(DEIXIS_ERROR_OUT_OF_RANGE, "%s: settings.calibrate_user_root %d is not 0 or 1", fn,
                s->calibrate_user_root);
  a.user_height_m = s->user_height_m;
  a.avatar_height_m = s->avatar_height_m;
  a.calibrate_user_root = s->calibrate_user_root == 1;
  a.user_root.position = vec3(s->user_root);
  a.user_root.yaw_deg = s->user_root[3];
  a.avatar_root.position = vec3(s->avatar_root);
  a.avatar_root.yaw_deg = s->avatar_root[3];
  a.transition_frames = s->transition_frames;
  a.max_source_lag_s = s->max_source_lag_s;
  try {
    auto created = deixis::Avatar::create(model->weights, a);
    if (!created) return fail(DEIXIS_ERROR_OUT_OF_RANGE, "%s: %s", fn, created.status.message().c_str());
    auto* h = new deixis_avatar;
    h->avatar = std::move(created.value);
    *out = h;
    return ok();
  } catch (...) {
    return fail(DEIXIS_ERROR_INTERNAL, "%s: out of memory", fn);
  }
}

deixis_status deixis_avatar_destroy(deixis_avatar* avatar) {
  DEIXIS_CHECK_AVATAR(avatar, "deixis_avatar_destroy")
  avatar->magic = kDeadMagic;
  delete avatar;
  return ok();
}

deixis_status deixis_avatar_reset(deixis_avatar* avatar) {
  DEIXIS_CHECK_AVATAR(avatar, "deixis_avatar_reset")
  avatar->avatar->reset();
  return ok();
}


deixis_status deixis_avatar_step(deixis_avatar* avatar, const deixis_tracking* t, const float user_target[3],
                                 const float avatar_target[3]) {
  DEIXIS_CHECK_AVATAR(avatar, "deixis_avatar_step")
  if (!t || !user_target || !avatar_target)
    return fail(DEIXIS_ERROR_NULL, "deixis_avatar_step: tracking, user_target or avatar_target is NULL");
  if (t->struct_size != sizeof(deixis_tracking))
    return fail(DEIXIS_ERROR_STRUCT_SIZE, "deixis_avatar_step: tracking.struct_size is %u, this library's is %u",
                static_cast<unsigned>(t->struct_size), static_cast<unsigned>(sizeof(deixis_tracking)));
  return from_status(avatar->avatar->step(tracking_input(*t), vec3(user_target), vec3(avatar_target)),
                     "deixis_avatar_step");
}

deixis_status deixis_avatars_step(deixis_avatar* const* avatars, const deixis_tracking* trackings,
                                  const float* user_targets, const float* avatar_targets, int32_t count,
                                  deixis_status* statuses) {
  constexpr const char* fn = "deixis_avatars_step";
  if (count < 0) return fail(DEIXIS_ERROR_OUT_OF_RANGE, "%s: count %d is below 0", fn, static_cast<int>(count));
  if (count == 0) return ok();
  if (!avatars || !trackings || !user_targets || !avatar_targets)
    return fail(DEIXIS_ERROR_NULL, "%s: avatars, trackings, user_targets or avatar_targets is NULL", fn);
  for (int32_t i = 0; i < count; ++i) {
    if (!avatars[i]) return fail(DEIXIS_ERROR_NULL, "%s: avatars[%d] is NULL", fn, static_cast<int>(i));
    if (!live(avatars[i]))
      return fail(DEIXIS_ERROR_BAD_HANDLE, "%s: avatars[%d] is not a live deixis_avatar handle", fn, static_cast<int>(i));
    if (trackings[i].struct_size != sizeof(deixis_tracking))
      return fail(DEIXIS_ERROR_STRUCT_SIZE, "%s: trackings[%d].struct_size is %u, this library's is %u", fn,
                  static_cast<int>(i), static_cast<unsigned>(trackings[i].struct_size),
                  static_cast<unsigned>(sizeof(deixis_tracking)));
  }
  // In groups of kGroup on the stack (no allocation); an avatar may appear
  // once in a call (two steps of one avatar in one batched frame would
  // corrupt its windows).
  constexpr int32_t kGroup = 64;
  char failed[sizeof last_error] = "";  // the last failing avatar's message, kept past the ones after it
  for (int32_t i = 0; i < count; ++i)
    for (int32_t j = i + 1; j < count && j < i + kGroup; ++j)
      if (avatars[i] == avatars[j])
        return fail(DEIXIS_ERROR_OUT_OF_RANGE, "%s: avatars[%d] and avatars[%d] are the same avatar", fn,
                    static_cast<int>(i), static_cast<int>(j));
  for (int32_t g = 0; g < count; g += kGroup) {
    const int32_t n = count - g < kGroup ? count - g : kGroup;
    deixis::Avatar* group[kGroup];
    deixis::TrackingInput inputs[kGroup];
    Eigen::Vector3f user[kGroup], avatar[kGroup];
    deixis::AvatarStatus result[kGroup];
    for (int32_t k = 0; k < n; ++k) {
      group[k] = avatars[g + k]->avatar.get();
      inputs[k] = tracking_input(trackings[g + k]);
      user[k] = vec3(user_targets + 3 * (g + k));
      avatar[k] = vec3(avatar_targets + 3 * (g + k));
    }
    deixis::step_avatars(group, inputs, user, avatar, result, n);
    for (int32_t k = 0; k < n; ++k) {
      const deixis_status s = from_status(result[k], fn);
      if (s < 0) std::memcpy(failed, last_error, sizeof failed);
      if (statuses) statuses[g + k] = s;
    }
  }
  std::memcpy(last_error, failed, sizeof failed);
  return DEIXIS_OK;
}

deixis_status deixis_avatar_step_frame(deixis_avatar* avatar, double time_s, const float head[7], const float wrist[7],
                                       const float fingertip[3], const float user_target[3],
                                       const float avatar_target[3]) {
  DEIXIS_CHECK_AVATAR(avatar, "deixis_avatar_step_frame")
  if (!head || !wrist || !fingertip || !user_target || !avatar_target)
    return fail(DEIXIS_ERROR_NULL, "deixis_avatar_step_frame: a pose, fingertip or target pointer is NULL");
  deixis::TrackingInput in;
  in.has_head = in.has_wrist = in.has_fingertip = true;
  in.head_time_s = in.wrist_time_s = in.fingertip_time_s = time_s;
  in.head_world = deixis::Pose{vec3(head), quat(head + 3)};
  in.wrist_world = deixis::Pose{vec3(wrist), quat(wrist + 3)};
  in.fingertip_world = vec3(fingertip);
  return from_status(avatar->avatar->step(in, vec3(user_target), vec3(avatar_target)), "deixis_avatar_step_frame");
}

deixis_status deixis_avatar_pose_at(const deixis_avatar* avatar, double t, deixis_effectors* e, float* local,
                                    float* world_rot, float* world_pos, int32_t capacity) {
  DEIXIS_CHECK_AVATAR(avatar, "deixis_avatar_pose_at")
  if (!e) return fail(DEIXIS_ERROR_NULL, "deixis_avatar_pose_at: effectors is NULL");
  if (e->struct_size != sizeof(deixis_effectors))
    return fail(DEIXIS_ERROR_STRUCT_SIZE, "deixis_avatar_pose_at: effectors.struct_size is %u, this library's is %u",
                static_cast<unsigned>(e->struct_size), static_cast<unsigned>(sizeof(deixis_effectors)));
  const int n = avatar->avatar->joint_count();
  if ((local || world_rot || world_pos) && capacity < n)
    return fail(DEIXIS_ERROR_OUT_OF_RANGE, "deixis_avatar_pose_at: joint_capacity %d is below the joint count %d",
                capacity, n);
  // The scratch pose belongs to the handle; one thread per avatar (deixis.h).
  deixis::AvatarPose& p = const_cast<deixis_avatar*>(avatar)->pose;
  const deixis::AvatarStatus s = avatar->avatar->pose_at(t, p);
  if (s != deixis::AvatarStatus::ok) return from_status(s, "deixis_avatar_pose_at");
  e->action = p.action == deixis::DeicticAction::touching ? DEIXIS_ACTION_TOUCHING : DEIXIS_ACTION_POINTING;
  e->time_s = p.time_s;
  e->network_frame = p.network_frame;
  put3(e->head_position, p.head_world.position);
  put4(e->head_rotation, p.head_world.rotation);
  put3(e->wrist_position, p.wrist_world.position);
  put4(e->wrist_rotation, p.wrist_world.rotation);
  put3(e->fingertip_position, p.fingertip_world);
  for (int j = 0; j < n; ++j) {
    const std::size_t k = static_cast<std::size_t>(j);
    if (local) put4(local + 4 * j, p.joint_local_rotation[k]);
    if (world_rot) put4(world_rot + 4 * j, p.joint_world_rotation[k]);
    if (world_pos) put3(world_pos + 3 * j, p.joint_world_position[k]);
  }
  return ok();
}

deixis_status deixis_avatar_joint_count(const deixis_avatar* avatar, int32_t* count) {
  DEIXIS_CHECK_AVATAR(avatar, "deixis_avatar_joint_count")
  if (!count) return fail(DEIXIS_ERROR_NULL, "deixis_avatar_joint_count: count is NULL");
  *count = avatar->avatar->joint_count();
  return ok();
}

deixis_status deixis_avatar_joint_name(const deixis_avatar* avatar, int32_t joint, const char** name) {
  DEIXIS_CHECK_AVATAR(avatar, "deixis_avatar_joint_name")
  if (!name) return fail(DEIXIS_ERROR_NULL, "deixis_avatar_joint_name: name is NULL");
  const char* n = avatar->avatar->joint_name(joint);
  if (!n)
    return fail(DEIXIS_ERROR_OUT_OF_RANGE, "deixis_avatar_joint_name: joint %d is outside 0 .. %d", joint,
                avatar->avatar->joint_count() - 1);
  *name = n;
  return ok();
}

deixis_status deixis_avatar_latest_output(const deixis_avatar* avatar, float y[21], float ik_tip[3], float ik_head[3]) {
  DEIXIS_CHECK_AVATAR(avatar, "deixis_avatar_latest_output")
  if (avatar->avatar->network_frames() == 0) return ok(DEIXIS_NO_POSE_YET);
  const deixis::NetworkFrame& f = avatar->avatar->latest_frame();
  const deixis::Convention c = avatar->avatar->settings().convention;
  if (y)
    for (int k = 0; k < 21; ++k) y[k] = f.effectors.y(k);
  const deixis::ik::Skeleton& s = avatar->avatar->skeleton();
  if (ik_tip) put3(ik_tip, deixis::point_from_model(f.pose.position_world[static_cast<std::size_t>(s.tip)], c));
  if (ik_head) put3(ik_head, deixis::point_from_model(f.pose.position_world[static_cast<std::size_t>(s.head)], c));
  return ok();
}

}  // extern "C"
