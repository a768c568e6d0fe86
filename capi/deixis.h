/* deixis C API (C99): retargets a user's pointing and touching to their
 * avatar in another room (ISMAR 2023, Kang et al.), for engines and
 * services that load libdeixis (Unity P/Invoke, Unreal, plain C).
 *
 * Handles are opaque. Every call returns a deixis_status; on an error,
 * deixis_last_error() gives a message for the calling thread. No exception,
 * no C++ type and (after deixis_avatar_create) no allocation crosses this
 * API.
 *
 * Threads: one avatar is used by one thread at a time (no call on an avatar
 * may overlap another on the same avatar); a model is read-only and may be
 * shared by any number of avatars on any threads. deixis_last_error is per
 * thread.
 *
 * Units and frames: every pose, point and root is in the convention chosen
 * in deixis_avatar_settings (the model's/Unity's left-handed y-up metres,
 * OpenXR's right-handed y-up -z-forward metres, or Unreal's z-up x-forward
 * centimetres); user inputs are in the user's room, outputs in the avatar's.
 * Quaternions are x, y, z, w. Times are seconds on the caller's clock. */
#ifndef DEIXIS_H
#define DEIXIS_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#if defined(DEIXIS_BUILDING_LIBRARY)
#define DEIXIS_API __declspec(dllexport)
#else
#define DEIXIS_API __declspec(dllimport)
#endif
#else
#define DEIXIS_API __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* The ABI this header describes; deixis_abi_version() returns the
 * library's. They must be equal. Raised on any change of a struct or of a
 * function's meaning. */
#define DEIXIS_ABI_VERSION 1

typedef enum deixis_status {
  DEIXIS_OK = 0,
  DEIXIS_SOURCE_HELD = 1,          /* ok; a frame ran with one source held at its last sample */
  DEIXIS_NO_POSE_YET = 2,          /* pose query before the first network frame; outputs untouched */
  DEIXIS_ERROR_NULL = -1,          /* a required pointer is NULL */
  DEIXIS_ERROR_BAD_HANDLE = -2,    /* not a live handle of the expected kind */
  DEIXIS_ERROR_STRUCT_SIZE = -3,   /* struct_size does not match this library's struct */
  DEIXIS_ERROR_OUT_OF_RANGE = -4,  /* a setting or argument outside its documented range */
  DEIXIS_ERROR_LOAD = -5,          /* a weights file or image could not be loaded */
  DEIXIS_ERROR_NON_FINITE = -6,    /* a NaN or infinity in an input: it was dropped */
  DEIXIS_ERROR_TIME = -7,          /* a sample not newer than its source's last: dropped */
  DEIXIS_ERROR_BAD_ROTATION = -8,  /* a quaternion more than 1 % off unit length: dropped */
  DEIXIS_ERROR_IK = -9,            /* the IK refused a frame; the last pose stands */
  DEIXIS_ERROR_INTERNAL = -10      /* a failure inside the library (out of memory at creation) */
} deixis_status;

typedef enum deixis_convention {
  DEIXIS_CONVENTION_MODEL = 0, /* = Unity: left-handed, x right, y up, z forward, metres */
  DEIXIS_CONVENTION_OPENXR = 1, /* right-handed, x right, y up, -z forward, metres */
  DEIXIS_CONVENTION_UNREAL = 2  /* left-handed, x forward, y right, z up, centimetres */
} deixis_convention;

typedef enum deixis_hand { DEIXIS_HAND_RIGHT = 0, DEIXIS_HAND_LEFT = 1 } deixis_hand;
typedef enum deixis_mode {
  DEIXIS_MODE_AUTOMATIC = 0, /* touching when the user's target is within 0.8 m x scale of the root */
  DEIXIS_MODE_POINTING = 1,
  DEIXIS_MODE_TOUCHING = 2
} deixis_mode;
typedef enum deixis_ik_solver { DEIXIS_IK_CCD = 0, DEIXIS_IK_FABRIK = 1 } deixis_ik_solver;
typedef enum deixis_action { DEIXIS_ACTION_POINTING = 0, DEIXIS_ACTION_TOUCHING = 1 } deixis_action;

typedef struct deixis_model deixis_model;
typedef struct deixis_avatar deixis_avatar;

/* Set once per avatar. Fill with deixis_avatar_settings_default first. */
typedef struct deixis_avatar_settings {
  uint32_t struct_size;       /* sizeof(deixis_avatar_settings) */
  int32_t convention;         /* deixis_convention */
  float user_height_m;        /* 0.5 .. 2.5; default 1.70 */
  float avatar_height_m;      /* 0.5 .. 2.5, or 0: the user's (default) */
  int32_t user_hand;          /* deixis_hand; the avatar points with the same hand */
  int32_t mode;               /* deixis_mode */
  int32_t calibrate_user_root; /* 1 (default): from the first head sample; 0: user_root */
  float user_root[4];         /* x, y, z, heading in degrees, as the convention measures yaw */
  float avatar_root[4];       /* the avatar's root in its room; default 0, 0, 0, 0 */
  int32_t ik_solver;          /* deixis_ik_solver; default CCD */
  int32_t transition_frames;  /* target switches glide over this many network frames, 0 .. 300; default 15 */
  float max_source_lag_s;     /* a source this far behind the others is held; (0, 10]; default 0.2 */
} deixis_avatar_settings;

/* New samples for one step. Each source is optional (has_* = 0 or 1) and
 * has its own time stamp; samples of a source must come in time order. */
typedef struct deixis_tracking {
  uint32_t struct_size; /* sizeof(deixis_tracking) */
  int32_t has_head;
  double head_time_s;
  float head_position[3]; /* between the eyes */
  float head_rotation[4];
  int32_t has_wrist;
  double wrist_time_s;
  float wrist_position[3]; /* the pointing hand's wrist */
  float wrist_rotation[4];
  int32_t has_fingertip;
  double fingertip_time_s;
  float fingertip_position[3]; /* index fingertip */
} deixis_tracking;

/* The avatar's end effectors at a display time, in its room. */
typedef struct deixis_effectors {
  uint32_t struct_size; /* sizeof(deixis_effectors) */
  int32_t action;       /* deixis_action */
  double time_s;
  uint64_t network_frame; /* index of the later network frame used */
  float head_position[3];
  float head_rotation[4];
  float wrist_position[3];
  float wrist_rotation[4];
  float fingertip_position[3];
} deixis_effectors;

DEIXIS_API int32_t deixis_abi_version(void);
DEIXIS_API const char* deixis_version(void); /* "0.2.0" */
/* The calling thread's last error message ("" if none); valid until this
 * thread's next deixis call. */
DEIXIS_API const char* deixis_last_error(void);

/* Models: reference-counted; an avatar keeps its model alive. */
DEIXIS_API deixis_status deixis_model_load_default(deixis_model** out);
DEIXIS_API deixis_status deixis_model_load_file(const char* path, deixis_model** out);
DEIXIS_API deixis_status deixis_model_load_memory(const void* data, size_t size, deixis_model** out);
DEIXIS_API deixis_status deixis_model_release(deixis_model* model);

DEIXIS_API deixis_status deixis_avatar_settings_default(deixis_avatar_settings* settings);
/* All memory of the avatar is taken here. */
DEIXIS_API deixis_status deixis_avatar_create(const deixis_model* model, const deixis_avatar_settings* settings,
                                              deixis_avatar** out);
DEIXIS_API deixis_status deixis_avatar_destroy(deixis_avatar* avatar);
/* Forgets the history (samples and frames); settings stay. */
DEIXIS_API deixis_status deixis_avatar_reset(deixis_avatar* avatar);

/* Takes samples and the two targets (user_target in the user's room,
 * avatar_target the corresponding point in the avatar's room) and runs
 * every network frame (30 fps) that has become due. */
DEIXIS_API deixis_status deixis_avatar_step(deixis_avatar* avatar, const deixis_tracking* tracking,
                                            const float user_target[3], const float avatar_target[3]);
/* The same for all three sources sampled at one time: head and wrist as
 * x, y, z, qx, qy, qz, qw; fingertip as x, y, z. */
DEIXIS_API deixis_status deixis_avatar_step_frame(deixis_avatar* avatar, double time_s, const float head_pose[7],
                                                  const float wrist_pose[7], const float fingertip[3],
                                                  const float user_target[3], const float avatar_target[3]);

/* deixis_avatar_step for `count` distinct avatars in one call (a scene of
 * many remote people, a server): their network frames run together, one
 * batched kernel call per frame for all of them, each avatar's IK after it.
 * Avatar i takes trackings[i], user_targets[3 i .. 3 i + 2] and
 * avatar_targets[3 i .. 3 i + 2], and ends as deixis_avatar_step would leave
 * it, to float rounding (the network's batched sums add in another order);
 * statuses[i] (NULL: not wanted) gets what deixis_avatar_step would have
 * returned for it, and deixis_last_error() the message of the last avatar
 * that failed ("" if none did). The call itself returns DEIXIS_OK, or an error for a bad
 * argument (a NULL array, a count below 0, a dead handle, an avatar listed
 * twice, a wrong struct_size), naming its index; then no avatar was
 * stepped. */
DEIXIS_API deixis_status deixis_avatars_step(deixis_avatar* const* avatars, const deixis_tracking* trackings,
                                             const float* user_targets, const float* avatar_targets, int32_t count,
                                             deixis_status* statuses);

/* The avatar at display_time_s: interpolated between the two network frames
 * around it, the newest held beyond it. Joint arrays are optional (NULL);
 * given, they hold joint_capacity joints (at least deixis_avatar_joint_count):
 * local rotations (x, y, z, w; relative to the parent joint, the first to
 * the avatar's root; identity = rest pose), world rotations, world
 * positions (x, y, z). */
DEIXIS_API deixis_status deixis_avatar_pose_at(const deixis_avatar* avatar, double display_time_s,
                                               deixis_effectors* effectors, float* joint_local_rotations,
                                               float* joint_world_rotations, float* joint_world_positions,
                                               int32_t joint_capacity);
DEIXIS_API deixis_status deixis_avatar_joint_count(const deixis_avatar* avatar, int32_t* count);
/* A joint's name (static for the avatar's life), e.g. "Hips", "RightHand". */
DEIXIS_API deixis_status deixis_avatar_joint_name(const deixis_avatar* avatar, int32_t joint, const char** name);
/* The newest network frame's raw output in the avatar's root frame (21
 * floats: model-and-features.md "Output"; pointing positions already
 * scaled) and the solved skeleton's fingertip and head in the avatar's
 * room (caller convention); any pointer may be NULL. */
DEIXIS_API deixis_status deixis_avatar_latest_output(const deixis_avatar* avatar, float network_output[21],
                                                     float ik_fingertip[3], float ik_head[3]);

#ifdef __cplusplus
}
#endif

#endif /* DEIXIS_H */
