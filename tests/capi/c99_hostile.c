/* Hostile use of the C API from C99: NULL pointers in every position, wrong
 * struct sizes, a handle of the wrong kind, each setting out of range in
 * turn, NaN and infinite samples, time going back, weights that are not a
 * file or are a truncated or corrupted image. Each call must return its
 * documented status with a non-empty deixis_last_error, leave its outputs
 * untouched, and leave the avatar usable; the message is the calling
 * thread's. The ASan/UBSan build checks that nothing crashes or reads out
 * of bounds on the way.
 *
 *   c99_hostile WEIGHTS.bin NOT_WEIGHTS_FILE
 * (the repository's weights/deixis-default.bin and any other file) */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "csv_table.h"
#include "deixis.h"

static int failures = 0, checks = 0;

/* The call returned `want`; an error status comes with a message. */
static void expect_status(deixis_status got, deixis_status want, const char* what, int line) {
  const char* message = deixis_last_error();
  ++checks;
  if (got != want) {
    fprintf(stderr, "c99_hostile.c:%d: %s: status %d, expected %d (last error: \"%s\")\n", line, what, (int)got,
            (int)want, message ? message : "(NULL)");
    ++failures;
  } else if (want < 0 && (!message || message[0] == '\0')) {
    fprintf(stderr, "c99_hostile.c:%d: %s: status %d but deixis_last_error is empty\n", line, what, (int)got);
    ++failures;
  }
}
#define EXPECT(call, want) expect_status((call), (want), #call, __LINE__)

static void expect_true(int ok, const char* what, int line) {
  ++checks;
  if (!ok) {
    fprintf(stderr, "c99_hostile.c:%d: %s does not hold\n", line, what);
    ++failures;
  }
}
#define EXPECT_TRUE(cond) expect_true((cond) != 0, #cond, __LINE__)

/* A standing user at time t, facing +z, pointing ahead (model convention). */
static const float kHead[7] = {0.0f, 1.6f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f};
static const float kWrist[7] = {0.22f, 1.3f, 0.35f, 0.0f, 0.0f, 0.0f, 1.0f};
static const float kTip[3] = {0.22f, 1.3f, 0.5f};
static const float kUserTarget[3] = {0.5f, 1.2f, 3.0f};
static const float kAvatarTarget[3] = {-1.0f, 1.0f, 2.5f};

static deixis_status step_at(deixis_avatar* a, double t) {
  return deixis_avatar_step_frame(a, t, kHead, kWrist, kTip, kUserTarget, kAvatarTarget);
}

static deixis_avatar* create_or_null(const deixis_model* m, const deixis_avatar_settings* s) {
  deixis_avatar* a = NULL;
  return deixis_avatar_create(m, s, &a) == DEIXIS_OK ? a : NULL;
}

/* create() with one setting changed must give `want` and, on failure, no avatar. */
static void expect_create(const deixis_model* m, const deixis_avatar_settings* s, deixis_status want, const char* what,
                          int line) {
  deixis_avatar* sentinel = (deixis_avatar*)&failures; /* must stay untouched on failure */
  deixis_avatar* a = sentinel;
  expect_status(deixis_avatar_create(m, s, &a), want, what, line);
  if (want == DEIXIS_OK) {
    expect_true(a != sentinel && a != NULL, "created avatar", line);
    if (a != sentinel && a != NULL) deixis_avatar_destroy(a);
  } else {
    expect_true(a == sentinel, "out untouched on a failed create", line);
  }
}
#define SETTING(field, value, want)                            \
  do {                                                         \
    deixis_avatar_settings s_ = defaults;                      \
    s_.field = value;                                          \
    expect_create(model, &s_, want, #field " = " #value, __LINE__); \
  } while (0)

static void null_pointers(deixis_model* model, deixis_avatar* avatar) {
  deixis_avatar_settings s;
  deixis_tracking t;
  deixis_effectors e;
  deixis_model* m = NULL;
  deixis_avatar* a = NULL;
  const char* name = NULL;
  int32_t count = 0;
  float joints[4 * 64];
  const unsigned char bytes[8] = {0};
  deixis_avatar_settings_default(&s);
  memset(&t, 0, sizeof t);
  t.struct_size = sizeof t;
  memset(&e, 0, sizeof e);
  e.struct_size = sizeof e;

  EXPECT(deixis_model_load_default(NULL), DEIXIS_ERROR_NULL);
  EXPECT(deixis_model_load_file(NULL, &m), DEIXIS_ERROR_NULL);
  EXPECT(deixis_model_load_file("weights.bin", NULL), DEIXIS_ERROR_NULL);
  EXPECT(deixis_model_load_memory(NULL, 100, &m), DEIXIS_ERROR_NULL);
  EXPECT(deixis_model_load_memory(bytes, sizeof bytes, NULL), DEIXIS_ERROR_NULL);
  EXPECT_TRUE(m == NULL);
  EXPECT(deixis_model_release(NULL), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_settings_default(NULL), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_create(NULL, &s, &a), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_create(model, NULL, &a), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_create(model, &s, NULL), DEIXIS_ERROR_NULL);
  EXPECT_TRUE(a == NULL);
  EXPECT(deixis_avatar_destroy(NULL), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_reset(NULL), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_step(NULL, &t, kUserTarget, kAvatarTarget), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_step(avatar, NULL, kUserTarget, kAvatarTarget), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_step(avatar, &t, NULL, kAvatarTarget), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_step(avatar, &t, kUserTarget, NULL), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_step_frame(NULL, 0.0, kHead, kWrist, kTip, kUserTarget, kAvatarTarget), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_step_frame(avatar, 0.0, NULL, kWrist, kTip, kUserTarget, kAvatarTarget), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_step_frame(avatar, 0.0, kHead, NULL, kTip, kUserTarget, kAvatarTarget), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_step_frame(avatar, 0.0, kHead, kWrist, NULL, kUserTarget, kAvatarTarget), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_step_frame(avatar, 0.0, kHead, kWrist, kTip, NULL, kAvatarTarget), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_step_frame(avatar, 0.0, kHead, kWrist, kTip, kUserTarget, NULL), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_pose_at(NULL, 0.0, &e, NULL, NULL, NULL, 0), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_pose_at(avatar, 0.0, NULL, joints, joints, joints, 64), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_joint_count(NULL, &count), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_joint_count(avatar, NULL), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_joint_name(NULL, 0, &name), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatar_joint_name(avatar, 0, NULL), DEIXIS_ERROR_NULL);
  EXPECT_TRUE(name == NULL);
  EXPECT(deixis_avatar_latest_output(NULL, NULL, NULL, NULL), DEIXIS_ERROR_NULL);
}

/* A model where an avatar belongs and the other way round. */
static void wrong_handles(deixis_model* model, deixis_avatar* avatar) {
  deixis_avatar* as_avatar = (deixis_avatar*)(void*)model;
  deixis_model* as_model = (deixis_model*)(void*)avatar;
  deixis_avatar_settings s;
  deixis_tracking t;
  deixis_effectors e;
  deixis_avatar* a = NULL;
  const char* name = NULL;
  int32_t count = -5;
  float y[21];
  deixis_avatar_settings_default(&s);
  memset(&t, 0, sizeof t);
  t.struct_size = sizeof t;
  memset(&e, 0, sizeof e);
  e.struct_size = sizeof e;

  EXPECT(deixis_avatar_create(as_model, &s, &a), DEIXIS_ERROR_BAD_HANDLE);
  EXPECT_TRUE(a == NULL);
  EXPECT(deixis_model_release(as_model), DEIXIS_ERROR_BAD_HANDLE);
  EXPECT(deixis_avatar_destroy(as_avatar), DEIXIS_ERROR_BAD_HANDLE);
  EXPECT(deixis_avatar_reset(as_avatar), DEIXIS_ERROR_BAD_HANDLE);
  EXPECT(deixis_avatar_step(as_avatar, &t, kUserTarget, kAvatarTarget), DEIXIS_ERROR_BAD_HANDLE);
  EXPECT(step_at(as_avatar, 0.0), DEIXIS_ERROR_BAD_HANDLE);
  EXPECT(deixis_avatar_pose_at(as_avatar, 0.0, &e, NULL, NULL, NULL, 0), DEIXIS_ERROR_BAD_HANDLE);
  EXPECT(deixis_avatar_joint_count(as_avatar, &count), DEIXIS_ERROR_BAD_HANDLE);
  EXPECT_TRUE(count == -5);
  EXPECT(deixis_avatar_joint_name(as_avatar, 0, &name), DEIXIS_ERROR_BAD_HANDLE);
  EXPECT_TRUE(name == NULL);
  EXPECT(deixis_avatar_latest_output(as_avatar, y, NULL, NULL), DEIXIS_ERROR_BAD_HANDLE);
}

static void struct_sizes(deixis_model* model, deixis_avatar* avatar) {
  const uint32_t wrong[3] = {0, 1, 0xffffffffu};
  int k;
  for (k = 0; k < 5; ++k) {
    deixis_avatar_settings s;
    deixis_tracking t;
    deixis_effectors e, before;
    deixis_avatar* a = NULL;
    /* 0, 1, all ones, one less, one more */
    const uint32_t bad_s = k < 3 ? wrong[k] : (uint32_t)(k == 3 ? sizeof s - 1 : sizeof s + 1);
    const uint32_t bad_t = k < 3 ? wrong[k] : (uint32_t)(k == 3 ? sizeof t - 1 : sizeof t + 1);
    const uint32_t bad_e = k < 3 ? wrong[k] : (uint32_t)(k == 3 ? sizeof e - 1 : sizeof e + 1);
    deixis_avatar_settings_default(&s);
    s.struct_size = bad_s;
    EXPECT(deixis_avatar_create(model, &s, &a), DEIXIS_ERROR_STRUCT_SIZE);
    EXPECT_TRUE(a == NULL);
    memset(&t, 0, sizeof t);
    t.struct_size = bad_t;
    EXPECT(deixis_avatar_step(avatar, &t, kUserTarget, kAvatarTarget), DEIXIS_ERROR_STRUCT_SIZE);
    memset(&e, 0x5a, sizeof e);
    e.struct_size = bad_e;
    before = e;
    EXPECT(deixis_avatar_pose_at(avatar, 0.0, &e, NULL, NULL, NULL, 0), DEIXIS_ERROR_STRUCT_SIZE);
    EXPECT_TRUE(memcmp(&e, &before, sizeof e) == 0);
  }
}

static void settings_out_of_range(deixis_model* model) {
  deixis_avatar_settings defaults;
  const float nan = (float)NAN, inf = (float)INFINITY;
  EXPECT(deixis_avatar_settings_default(&defaults), DEIXIS_OK);
  EXPECT_TRUE(defaults.struct_size == sizeof defaults);
  EXPECT_TRUE(defaults.user_height_m == 1.70f && defaults.avatar_height_m == 0.0f);
  EXPECT_TRUE(defaults.calibrate_user_root == 1 && defaults.transition_frames == 15);
  expect_create(model, &defaults, DEIXIS_OK, "the defaults", __LINE__);

  SETTING(convention, -1, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(convention, 3, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(convention, DEIXIS_CONVENTION_UNREAL, DEIXIS_OK);
  SETTING(user_height_m, 0.49f, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(user_height_m, 2.51f, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(user_height_m, 0.0f, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(user_height_m, nan, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(user_height_m, inf, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(user_height_m, 0.5f, DEIXIS_OK);
  SETTING(user_height_m, 2.5f, DEIXIS_OK);
  SETTING(avatar_height_m, -1.0f, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(avatar_height_m, 0.3f, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(avatar_height_m, 2.6f, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(avatar_height_m, nan, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(avatar_height_m, 1.2f, DEIXIS_OK);
  SETTING(user_hand, -1, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(user_hand, 2, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(user_hand, DEIXIS_HAND_LEFT, DEIXIS_OK);
  SETTING(mode, -1, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(mode, 3, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(mode, DEIXIS_MODE_TOUCHING, DEIXIS_OK);
  SETTING(calibrate_user_root, 2, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(calibrate_user_root, -1, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(calibrate_user_root, 0, DEIXIS_OK);
  SETTING(ik_solver, -1, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(ik_solver, 2, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(ik_solver, DEIXIS_IK_FABRIK, DEIXIS_OK);
  SETTING(transition_frames, -1, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(transition_frames, 301, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(transition_frames, 0, DEIXIS_OK);
  SETTING(transition_frames, 300, DEIXIS_OK);
  SETTING(max_source_lag_s, 0.0f, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(max_source_lag_s, -0.1f, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(max_source_lag_s, 10.5f, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(max_source_lag_s, nan, DEIXIS_ERROR_OUT_OF_RANGE);
  SETTING(max_source_lag_s, 10.0f, DEIXIS_OK);
  {
    int k;
    for (k = 0; k < 4; ++k) {
      /* each root component non-finite in turn; the user's root counts only when not calibrated */
      deixis_avatar_settings s = defaults;
      s.avatar_root[k] = k % 2 ? inf : nan;
      expect_create(model, &s, DEIXIS_ERROR_OUT_OF_RANGE, "avatar_root[k] not finite", __LINE__);
      s = defaults;
      s.calibrate_user_root = 0;
      s.user_root[k] = k % 2 ? -inf : nan;
      expect_create(model, &s, DEIXIS_ERROR_OUT_OF_RANGE, "user_root[k] not finite", __LINE__);
      s.calibrate_user_root = 1; /* then ignored */
      expect_create(model, &s, DEIXIS_OK, "calibrated: user_root[k] ignored", __LINE__);
    }
  }
}

/* One step with a bad input on a fresh avatar gives `want`, no pose, and
 * the next good step (a later time) makes the first network frame. */
static void expect_rejected(const deixis_model* model, const float head[7], const float wrist[7], const float tip[3],
                            const float user_target[3], double time, deixis_status want, const char* what, int line) {
  deixis_avatar_settings s;
  deixis_effectors e;
  deixis_avatar* a;
  deixis_avatar_settings_default(&s);
  a = create_or_null(model, &s);
  expect_true(a != NULL, "avatar created", line);
  if (!a) return;
  memset(&e, 0, sizeof e);
  e.struct_size = sizeof e;
  expect_status(deixis_avatar_step_frame(a, time, head, wrist, tip, user_target, kAvatarTarget), want, what, line);
  expect_status(deixis_avatar_pose_at(a, 0.0, &e, NULL, NULL, NULL, 0), DEIXIS_NO_POSE_YET, "no pose after it", line);
  expect_status(step_at(a, 0.5), DEIXIS_OK, "the next good step", line);
  expect_status(deixis_avatar_pose_at(a, 0.5, &e, NULL, NULL, NULL, 0), DEIXIS_OK, "a pose after that", line);
  expect_true(e.time_s == 0.5 && isfinite(e.fingertip_position[0]) && isfinite(e.wrist_rotation[3]), "finite pose",
              line);
  deixis_avatar_destroy(a);
}

/* Rejected samples leave the avatar as it was: the next good one runs. */
static void bad_samples(deixis_model* model) {
  deixis_avatar_settings s;
  deixis_avatar* a;
  deixis_effectors e, before;
  float y[21], tip[3];
  float bad[7];
  const char* name = NULL;
  int32_t count = 0;
  float* joints;
  int k;
  deixis_avatar_settings_default(&s);
  a = create_or_null(model, &s);
  EXPECT_TRUE(a != NULL);
  if (!a) return;

  memset(&e, 0x33, sizeof e);
  e.struct_size = sizeof e;
  before = e;
  EXPECT(deixis_avatar_pose_at(a, 0.0, &e, NULL, NULL, NULL, 0), DEIXIS_NO_POSE_YET);
  EXPECT_TRUE(memcmp(&e, &before, sizeof e) == 0);
  EXPECT(deixis_avatar_latest_output(a, y, tip, NULL), DEIXIS_NO_POSE_YET);

  /* NaN and infinity in each component of each input in turn, a NaN
   * time, a quaternion 2 % off unit length and a zero one: each on a fresh
   * avatar (the other sources' samples of the call are taken) */
  for (k = 0; k < 7; ++k) {
    memcpy(bad, kHead, sizeof bad);
    bad[k] = (float)NAN;
    expect_rejected(model, bad, kWrist, kTip, kUserTarget, 0.0, DEIXIS_ERROR_NON_FINITE, "head NaN", __LINE__);
    memcpy(bad, kWrist, sizeof bad);
    bad[k] = (float)INFINITY;
    expect_rejected(model, kHead, bad, kTip, kUserTarget, 0.0, DEIXIS_ERROR_NON_FINITE, "wrist inf", __LINE__);
  }
  for (k = 0; k < 3; ++k) {
    memcpy(bad, kTip, 3 * sizeof(float));
    bad[k] = (float)NAN;
    expect_rejected(model, kHead, kWrist, bad, kUserTarget, 0.0, DEIXIS_ERROR_NON_FINITE, "fingertip NaN", __LINE__);
    memcpy(bad, kUserTarget, 3 * sizeof(float));
    bad[k] = -(float)INFINITY;
    expect_rejected(model, kHead, kWrist, kTip, bad, 0.0, DEIXIS_ERROR_NON_FINITE, "user target inf", __LINE__);
  }
  expect_rejected(model, kHead, kWrist, kTip, kUserTarget, NAN, DEIXIS_ERROR_TIME, "time NaN", __LINE__);
  expect_rejected(model, kHead, kWrist, kTip, kUserTarget, INFINITY, DEIXIS_ERROR_TIME, "time inf", __LINE__);
  memcpy(bad, kHead, sizeof bad);
  bad[6] = 1.02f;
  expect_rejected(model, bad, kWrist, kTip, kUserTarget, 0.0, DEIXIS_ERROR_BAD_ROTATION, "head |q| 1.02", __LINE__);
  memcpy(bad, kWrist, sizeof bad);
  bad[3] = bad[4] = bad[5] = bad[6] = 0.0f;
  expect_rejected(model, kHead, bad, kTip, kUserTarget, 0.0, DEIXIS_ERROR_BAD_ROTATION, "wrist q = 0", __LINE__);
  EXPECT(deixis_avatar_pose_at(a, 0.0, &e, NULL, NULL, NULL, 0), DEIXIS_NO_POSE_YET);

  /* the first good sample makes the first network frame */
  EXPECT(step_at(a, 0.0), DEIXIS_OK);
  EXPECT(deixis_avatar_pose_at(a, 0.0, &e, NULL, NULL, NULL, 0), DEIXIS_OK);
  EXPECT_TRUE(e.network_frame == 0 && isfinite(e.fingertip_position[0]) && isfinite(e.head_rotation[3]));
  EXPECT(step_at(a, 1.0 / 30.0), DEIXIS_OK);

  /* time going back, and the same time again, for each way in */
  EXPECT(step_at(a, 0.0), DEIXIS_ERROR_TIME);
  EXPECT(step_at(a, 1.0 / 30.0), DEIXIS_ERROR_TIME);
  {
    deixis_tracking t;
    memset(&t, 0, sizeof t);
    t.struct_size = sizeof t;
    t.has_head = 1;
    t.head_time_s = 0.01;
    memcpy(t.head_position, kHead, sizeof t.head_position);
    memcpy(t.head_rotation, kHead + 3, sizeof t.head_rotation);
    EXPECT(deixis_avatar_step(a, &t, kUserTarget, kAvatarTarget), DEIXIS_ERROR_TIME);
    t.head_time_s = 2.0 / 30.0;
    t.head_position[1] = (float)NAN;
    EXPECT(deixis_avatar_step(a, &t, kUserTarget, kAvatarTarget), DEIXIS_ERROR_NON_FINITE);
  }
  /* a NaN target */
  memcpy(bad, kUserTarget, 3 * sizeof(float));
  bad[2] = (float)NAN;
  EXPECT(deixis_avatar_step_frame(a, 2.0 / 30.0, kHead, kWrist, kTip, bad, kAvatarTarget), DEIXIS_ERROR_NON_FINITE);
  EXPECT(deixis_avatar_step_frame(a, 3.0 / 30.0, kHead, kWrist, kTip, kUserTarget, bad), DEIXIS_ERROR_NON_FINITE);
  EXPECT(step_at(a, 4.0 / 30.0), DEIXIS_OK);
  EXPECT(deixis_avatar_latest_output(a, y, tip, NULL), DEIXIS_OK);
  EXPECT_TRUE(isfinite(y[0]) && isfinite(tip[0]) && isfinite(tip[1]) && isfinite(tip[2]));

  /* queries out of range */
  EXPECT(deixis_avatar_pose_at(a, NAN, &e, NULL, NULL, NULL, 0), DEIXIS_ERROR_NON_FINITE);
  EXPECT(deixis_avatar_joint_count(a, &count), DEIXIS_OK);
  EXPECT_TRUE(count > 0);
  joints = (float*)malloc(sizeof(float) * 4 * (size_t)(count > 0 ? count : 1));
  if (joints) {
    EXPECT(deixis_avatar_pose_at(a, 0.1, &e, joints, NULL, NULL, count - 1), DEIXIS_ERROR_OUT_OF_RANGE);
    EXPECT(deixis_avatar_pose_at(a, 0.1, &e, NULL, NULL, joints, -1), DEIXIS_ERROR_OUT_OF_RANGE);
    EXPECT(deixis_avatar_pose_at(a, 0.1, &e, joints, joints, NULL, count), DEIXIS_OK);
    free(joints);
  }
  EXPECT(deixis_avatar_pose_at(a, 0.1, &e, NULL, NULL, NULL, 0), DEIXIS_OK); /* no joints asked: no capacity needed */
  EXPECT(deixis_avatar_joint_name(a, -1, &name), DEIXIS_ERROR_OUT_OF_RANGE);
  EXPECT(deixis_avatar_joint_name(a, count, &name), DEIXIS_ERROR_OUT_OF_RANGE);
  EXPECT_TRUE(name == NULL);
  EXPECT(deixis_avatar_joint_name(a, 0, &name), DEIXIS_OK);
  EXPECT_TRUE(name != NULL && strcmp(name, "Hips") == 0);

  /* reset forgets the history: no pose, and an earlier clock is accepted again */
  EXPECT(deixis_avatar_reset(a), DEIXIS_OK);
  EXPECT(deixis_avatar_pose_at(a, 0.1, &e, NULL, NULL, NULL, 0), DEIXIS_NO_POSE_YET);
  EXPECT(step_at(a, 0.0), DEIXIS_OK);
  EXPECT(deixis_avatar_destroy(a), DEIXIS_OK);
}

static void bad_weights(const char* weights_path, const char* not_weights_path) {
  deixis_model* sentinel = (deixis_model*)&failures;
  deixis_model* m = sentinel;
  unsigned char* image;
  unsigned char* copy;
  size_t size = 0, k;
  const char* paths[3];
  paths[0] = "/";                                /* a directory */
  paths[1] = "/nonexistent-deixis-dir/model.bin"; /* nothing there */
  paths[2] = not_weights_path;                   /* a file, not weights */
  for (k = 0; k < 3; ++k) {
    EXPECT(deixis_model_load_file(paths[k], &m), DEIXIS_ERROR_LOAD);
    EXPECT_TRUE(m == sentinel);
  }
  EXPECT(deixis_model_load_file("", &m), DEIXIS_ERROR_LOAD);
  EXPECT_TRUE(m == sentinel);

  image = read_whole_file(weights_path, &size);
  EXPECT_TRUE(image != NULL && size > 1024);
  if (!image || size <= 1024) return;
  copy = (unsigned char*)malloc(size);
  if (!copy) return;
  /* the whole image loads from memory and from its file */
  m = NULL;
  EXPECT(deixis_model_load_memory(image, size, &m), DEIXIS_OK);
  EXPECT_TRUE(m != NULL);
  if (m) EXPECT(deixis_model_release(m), DEIXIS_OK);
  m = NULL;
  EXPECT(deixis_model_load_file(weights_path, &m), DEIXIS_OK);
  if (m) EXPECT(deixis_model_release(m), DEIXIS_OK);
  /* truncated: each in an exact-size copy, so that ASan sees any read past its end */
  {
    const size_t cuts[6] = {0, 1, 8, 64, size / 2, size - 1};
    for (k = 0; k < 6; ++k) {
      unsigned char* part = (unsigned char*)malloc(cuts[k] ? cuts[k] : 1);
      if (!part) continue;
      memcpy(part, image, cuts[k]);
      m = sentinel;
      EXPECT(deixis_model_load_memory(part, cuts[k], &m), DEIXIS_ERROR_LOAD);
      EXPECT_TRUE(m == sentinel);
      free(part);
    }
  }
  /* one byte flipped in the middle (inside the tensors: the checksum or a check must catch it) */
  memcpy(copy, image, size);
  copy[size / 2] ^= 0x40;
  m = sentinel;
  EXPECT(deixis_model_load_memory(copy, size, &m), DEIXIS_ERROR_LOAD);
  EXPECT_TRUE(m == sentinel);
  free(copy);
  free(image);
}

/* deixis_last_error is per thread: another thread starts with "" and its
 * own error does not overwrite this thread's. */
static void* other_thread(void* arg) {
  char* seen = (char*)arg;
  deixis_model* m = NULL;
  strncpy(seen, deixis_last_error(), 255);
  seen[255] = '\0';
  if (deixis_model_load_file("/nonexistent-deixis-thread/w.bin", &m) != DEIXIS_ERROR_LOAD ||
      strstr(deixis_last_error(), "nonexistent-deixis-thread") == NULL)
    seen[0] = '!';
  return NULL;
}

static void per_thread_error(void) {
  char seen[256];
  char mine[512];
  pthread_t thread;
  EXPECT(deixis_model_load_default(NULL), DEIXIS_ERROR_NULL);
  strncpy(mine, deixis_last_error(), sizeof mine - 1);
  mine[sizeof mine - 1] = '\0';
  memset(seen, 'x', sizeof seen);
  EXPECT_TRUE(pthread_create(&thread, NULL, other_thread, seen) == 0 && pthread_join(thread, NULL) == 0);
  EXPECT_TRUE(seen[0] == '\0'); /* "" in the new thread, and its own error was its own */
  EXPECT_TRUE(strcmp(deixis_last_error(), mine) == 0 && strstr(mine, "deixis_model_load_default") != NULL);
}

/* deixis_avatars_step: refused arguments step no avatar; accepted, three
 * avatars (one with a NaN target once) end as three stepped one by one
 * (within 0.3 mm: float rounding carried by the autoregressive network),
 * with the same statuses. */
static deixis_tracking tracking_at(double t, float sway) {
  deixis_tracking k;
  memset(&k, 0, sizeof k);
  k.struct_size = sizeof k;
  k.has_head = k.has_wrist = k.has_fingertip = 1;
  k.head_time_s = k.wrist_time_s = k.fingertip_time_s = t;
  memcpy(k.head_position, kHead, sizeof k.head_position);
  memcpy(k.head_rotation, kHead + 3, sizeof k.head_rotation);
  memcpy(k.wrist_position, kWrist, sizeof k.wrist_position);
  memcpy(k.wrist_rotation, kWrist + 3, sizeof k.wrist_rotation);
  memcpy(k.fingertip_position, kTip, sizeof k.fingertip_position);
  k.fingertip_position[0] += sway * (float)sin(3.0 * t);
  k.fingertip_position[1] += sway * (float)cos(2.0 * t);
  return k;
}

static void many_avatars(const deixis_model* model) {
  enum { kN = 3 };
  deixis_avatar* alone[kN];
  deixis_avatar* together[kN];
  deixis_avatar_settings s;
  deixis_tracking k[kN];
  float user[3 * kN], avatar[3 * kN];
  deixis_status st[kN], want[kN];
  deixis_effectors ea, eb;
  int i, f, n;
  double worst = 0.0;
  deixis_avatar_settings_default(&s);
  for (i = 0; i < kN; ++i) {
    s.avatar_height_m = 1.5f + 0.15f * (float)i;
    s.ik_solver = i == 1 ? DEIXIS_IK_FABRIK : DEIXIS_IK_CCD;
    alone[i] = create_or_null(model, &s);
    together[i] = create_or_null(model, &s);
    EXPECT_TRUE(alone[i] != NULL && together[i] != NULL);
    if (!alone[i] || !together[i]) return;
    k[i] = tracking_at(0.0, 0.1f);
    memcpy(user + 3 * i, kUserTarget, sizeof kUserTarget);
    memcpy(avatar + 3 * i, kAvatarTarget, sizeof kAvatarTarget);
  }
  /* Refused: nothing is stepped (no avatar has a pose afterwards). */
  EXPECT(deixis_avatars_step(NULL, k, user, avatar, kN, st), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatars_step(together, NULL, user, avatar, kN, st), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatars_step(together, k, NULL, avatar, kN, st), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatars_step(together, k, user, NULL, kN, st), DEIXIS_ERROR_NULL);
  EXPECT(deixis_avatars_step(together, k, user, avatar, -1, st), DEIXIS_ERROR_OUT_OF_RANGE);
  {
    deixis_avatar* twice[kN] = {together[0], together[1], together[0]};
    deixis_avatar* with_null[kN] = {together[0], NULL, together[2]};
    deixis_avatar* with_model[kN] = {together[0], together[1], (deixis_avatar*)(void*)model};
    deixis_tracking bad[kN];
    memcpy(bad, k, sizeof bad);
    bad[2].struct_size = 4;
    EXPECT(deixis_avatars_step(twice, k, user, avatar, kN, st), DEIXIS_ERROR_OUT_OF_RANGE);
    EXPECT_TRUE(strstr(deixis_last_error(), "avatars[0] and avatars[2]") != NULL);
    EXPECT(deixis_avatars_step(with_null, k, user, avatar, kN, st), DEIXIS_ERROR_NULL);
    EXPECT(deixis_avatars_step(with_model, k, user, avatar, kN, st), DEIXIS_ERROR_BAD_HANDLE);
    EXPECT(deixis_avatars_step(together, bad, user, avatar, kN, st), DEIXIS_ERROR_STRUCT_SIZE);
  }
  EXPECT(deixis_avatars_step(together, k, user, avatar, 0, NULL), DEIXIS_OK);
  eb.struct_size = sizeof eb;
  for (i = 0; i < kN; ++i) EXPECT(deixis_avatar_pose_at(together[i], 0.0, &eb, NULL, NULL, NULL, 0), DEIXIS_NO_POSE_YET);

  /* Accepted: 300 frames, each avatar with its own sway. */
  ea.struct_size = sizeof ea;
  for (f = 0; f < 300; ++f) {
    const double t = f / 30.0;
    for (i = 0; i < kN; ++i) {
      k[i] = tracking_at(t, 0.05f * (float)(i + 1));
      user[3 * i] = kUserTarget[0] + (f >= 150 ? 0.8f : 0.0f); /* a target switch */
    }
    user[3] = f == 40 ? (float)NAN : user[0];
    for (i = 0; i < kN; ++i) want[i] = deixis_avatar_step(alone[i], &k[i], user + 3 * i, avatar + 3 * i);
    EXPECT(deixis_avatars_step(together, k, user, avatar, kN, st), DEIXIS_OK);
    if (f == 40) EXPECT_TRUE(strstr(deixis_last_error(), "NaN") != NULL);
    for (i = 0; i < kN; ++i) {
      EXPECT_TRUE(st[i] == want[i]);
      if (deixis_avatar_pose_at(alone[i], t, &ea, NULL, NULL, NULL, 0) != DEIXIS_OK) continue;
      EXPECT_TRUE(deixis_avatar_pose_at(together[i], t, &eb, NULL, NULL, NULL, 0) == DEIXIS_OK);
      for (n = 0; n < 3; ++n) {
        const double d = fabs((double)ea.fingertip_position[n] - eb.fingertip_position[n]);
        if (d > worst) worst = d;
      }
    }
  }
  EXPECT_TRUE(worst < 3e-4);
  printf("c99_hostile: deixis_avatars_step against single steps, worst fingertip difference %.2g m\n", worst);
  for (i = 0; i < kN; ++i) {
    deixis_avatar_destroy(alone[i]);
    deixis_avatar_destroy(together[i]);
  }
}

int main(int argc, char** argv) {
  deixis_model* model = NULL;
  deixis_avatar* avatar = NULL;
  deixis_avatar_settings s;
  if (argc != 3) {
    fprintf(stderr, "usage: c99_hostile WEIGHTS.bin NOT_WEIGHTS_FILE\n");
    return 2;
  }
  EXPECT_TRUE(deixis_abi_version() == DEIXIS_ABI_VERSION);
  EXPECT_TRUE(deixis_version() != NULL && deixis_version()[0] != '\0');
  EXPECT_TRUE(deixis_last_error() != NULL);
  EXPECT(deixis_model_load_default(&model), DEIXIS_OK);
  deixis_avatar_settings_default(&s);
  if (model) EXPECT(deixis_avatar_create(model, &s, &avatar), DEIXIS_OK);
  if (!model || !avatar) {
    fprintf(stderr, "c99_hostile: no model or avatar to test with: %s\n", deixis_last_error());
    return 1;
  }
  null_pointers(model, avatar);
  wrong_handles(model, avatar);
  struct_sizes(model, avatar);
  settings_out_of_range(model);
  bad_samples(model);
  bad_weights(argv[1], argv[2]);
  per_thread_error();
  many_avatars(model);
  /* the shared avatar survived every refused call */
  EXPECT(step_at(avatar, 0.0), DEIXIS_OK);
  EXPECT(deixis_avatar_destroy(avatar), DEIXIS_OK);
  EXPECT(deixis_model_release(model), DEIXIS_OK);
  printf("c99_hostile: %d checks, %d failed\n", checks, failures);
  return failures ? 1 : 0;
}
