/* A plain C99 client of libdeixis: drives a session CSV (the CLI's input
 * format, model convention, one row per network frame) through the C API
 * and checks every value against `deixis retarget`'s output for the same
 * session.
 *
 *   c99_client [OPTIONS] SESSION.csv CLI_OUTPUT.csv [OUT.csv]
 *
 * OPTIONS are the CLI's that are avatar settings (--user-height,
 * --avatar-height, --user-root, --avatar-root, --handedness, --ik, --mode),
 * given to both, so that each setting's way through the API is checked.
 *
 * For each row: deixis_avatar_step_frame at the row's time, then
 * deixis_avatar_pose_at at that time (effectors and joints) and
 * deixis_avatar_latest_output (y0..y20, the IK's fingertip and head). The
 * CLI prints %.7g, so a value agrees when |c - cli| <= 1e-6 + 2e-6 |cli|
 * (half a unit in the 7th significant digit is at most 5e-7 |cli|; the rest
 * is margin for the interpolation at a row time a few 1e-10 s off the
 * network frame's). OUT.csv, if given, gets the same columns as the CLI's.
 * Exit 0: all agree; 1: a mismatch or an API error; 2: bad usage or input. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "deixis.h"
#include "csv_table.h"

#define OUT_COLUMNS 48 /* frame, time, 7 + 7 + 3 effectors, 21 outputs, 6 IK */
#define ABS_TOL 1e-6
#define REL_TOL 2e-6

static const char* const kSessionColumns[] = {
    "time",    "head_px", "head_py", "head_pz", "head_qx", "head_qy", "head_qz", "head_qw",
    "hand_px", "hand_py", "hand_pz", "hand_qx", "hand_qy", "hand_qz", "hand_qw", "tip_px",
    "tip_py",  "tip_pz",  "user_target_x", "user_target_y", "user_target_z", "avatar_target_x",
    "avatar_target_y", "avatar_target_z"};
enum { SESSION_COLUMNS = sizeof kSessionColumns / sizeof kSessionColumns[0] };

static void output_names(char names[OUT_COLUMNS][CSV_TABLE_MAX_NAME]) {
  static const char* const fixed[] = {"frame",   "time",    "head_px", "head_py", "head_pz", "head_qx",
                                      "head_qy", "head_qz", "head_qw", "hand_px", "hand_py", "hand_pz",
                                      "hand_qx", "hand_qy", "hand_qz", "hand_qw", "tip_px",  "tip_py",
                                      "tip_pz"};
  static const char* const ik[] = {"ik_tip_px", "ik_tip_py", "ik_tip_pz", "ik_head_px", "ik_head_py", "ik_head_pz"};
  int i;
  for (i = 0; i < 19; ++i) strcpy(names[i], fixed[i]);
  for (i = 0; i < 21; ++i) sprintf(names[19 + i], "y%d", i);
  for (i = 0; i < 6; ++i) strcpy(names[40 + i], ik[i]);
  /* two more: the joints' world positions of fingertip and head, checked against ik_tip and ik_head */
  strcpy(names[46], "joint_tip");
  strcpy(names[47], "joint_head");
}

static void normalise_quaternion(const csv_table* t, size_t row, const int col[4], float out[4]) {
  double q[4], n = 0.0;
  int k;
  for (k = 0; k < 4; ++k) {
    q[k] = csv_table_at(t, row, col[k]);
    n += q[k] * q[k];
  }
  n = sqrt(n);
  for (k = 0; k < 4; ++k) out[k] = (float)(q[k] / n);
}

/* "x,y,z,yaw" into four floats. */
static int parse_root(const char* text, float root[4]) {
  char* end = NULL;
  int k;
  for (k = 0; k < 4; ++k) {
    root[k] = (float)strtod(text, &end);
    if (end == text || (k < 3 && *end != ',') || (k == 3 && *end != '\0')) return 0;
    text = end + 1;
  }
  return 1;
}

/* The CLI's options that are avatar settings, into `s`; returns the index
 * of the first argument that is not an option, or -1. */
static int parse_options(int argc, char** argv, deixis_avatar_settings* s) {
  int i;
  for (i = 1; i < argc && argv[i][0] == '-' && argv[i][1] == '-'; i += 2) {
    const char* o = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : NULL;
    if (!v) return -1;
    if (strcmp(o, "--user-height") == 0) s->user_height_m = (float)atof(v);
    else if (strcmp(o, "--avatar-height") == 0) s->avatar_height_m = (float)atof(v);
    else if (strcmp(o, "--avatar-root") == 0) { if (!parse_root(v, s->avatar_root)) return -1; }
    else if (strcmp(o, "--user-root") == 0) {
      if (!parse_root(v, s->user_root)) return -1;
      s->calibrate_user_root = 0;
    } else if (strcmp(o, "--handedness") == 0) s->user_hand = strcmp(v, "left") == 0 ? DEIXIS_HAND_LEFT : DEIXIS_HAND_RIGHT;
    else if (strcmp(o, "--ik") == 0) s->ik_solver = strcmp(v, "fabrik") == 0 ? DEIXIS_IK_FABRIK : DEIXIS_IK_CCD;
    else if (strcmp(o, "--mode") == 0)
      s->mode = strcmp(v, "pointing") == 0 ? DEIXIS_MODE_POINTING
              : strcmp(v, "touching") == 0 ? DEIXIS_MODE_TOUCHING : DEIXIS_MODE_AUTOMATIC;
    else return -1;
  }
  return i;
}

static int api_failed(const char* call, deixis_status s, size_t row) {
  fprintf(stderr, "c99_client: row %lu: %s returned %d: %s\n", (unsigned long)row, call, (int)s, deixis_last_error());
  return 1;
}

static int joint_index(const deixis_avatar* avatar, int32_t count, const char* name) {
  int32_t j;
  for (j = 0; j < count; ++j) {
    const char* n = NULL;
    if (deixis_avatar_joint_name(avatar, j, &n) == DEIXIS_OK && n && strcmp(n, name) == 0) return (int)j;
  }
  return -1;
}

int main(int argc, char** argv) {
  char error[512];
  char names[OUT_COLUMNS][CSV_TABLE_MAX_NAME];
  int session_col[SESSION_COLUMNS];
  int cli_col[46];
  int frame_col;
  csv_table session, cli;
  deixis_model* model = NULL;
  deixis_avatar* avatar = NULL;
  deixis_avatar_settings settings;
  int32_t joints = 0;
  int tip_joint, head_joint, i, first, result = 0;
  size_t row, mismatches = 0, compared = 0;
  double worst = 0.0;
  FILE* out = NULL;
  float* joint_local = NULL;
  float* joint_world_rot = NULL;
  float* joint_world_pos = NULL;

  {
    deixis_status s = deixis_avatar_settings_default(&settings); /* the CLI's defaults */
    if (s != DEIXIS_OK) return api_failed("deixis_avatar_settings_default", s, 0);
  }
  first = parse_options(argc, argv, &settings);
  if (first < 0 || argc - first < 2 || argc - first > 3) {
    fprintf(stderr, "usage: c99_client [CLI options: --user-height M --avatar-height M --user-root x,y,z,yaw\n"
                    "         --avatar-root x,y,z,yaw --handedness H --ik S --mode M] SESSION.csv CLI_OUTPUT.csv [OUT.csv]\n");
    return 2;
  }
  argv += first - 1; /* argv[1]: the session, as without options */
  argc -= first - 1;
  if (deixis_abi_version() != DEIXIS_ABI_VERSION) {
    fprintf(stderr, "c99_client: library ABI %d, header %d\n", (int)deixis_abi_version(), DEIXIS_ABI_VERSION);
    return 1;
  }
  if (!csv_table_read(argv[1], &session, error, sizeof error) || !csv_table_read(argv[2], &cli, error, sizeof error)) {
    fprintf(stderr, "c99_client: %s\n", error);
    return 2;
  }
  for (i = 0; i < SESSION_COLUMNS; ++i)
    if ((session_col[i] = csv_table_column(&session, kSessionColumns[i])) < 0) {
      fprintf(stderr, "c99_client: %s: no column %s\n", argv[1], kSessionColumns[i]);
      return 2;
    }
  frame_col = csv_table_column(&session, "frame"); /* optional, as for the CLI */
  output_names(names);
  for (i = 0; i < 46; ++i)
    if ((cli_col[i] = csv_table_column(&cli, names[i])) < 0) {
      fprintf(stderr, "c99_client: %s: no column %s\n", argv[2], names[i]);
      return 2;
    }
  if (cli.row_count != session.row_count) {
    fprintf(stderr, "c99_client: %lu session rows but %lu CLI rows\n", (unsigned long)session.row_count,
            (unsigned long)cli.row_count);
    return 1;
  }

  {
    deixis_status s = deixis_model_load_default(&model);
    if (s != DEIXIS_OK) return api_failed("deixis_model_load_default", s, 0);
    s = deixis_avatar_create(model, &settings, &avatar);
    if (s != DEIXIS_OK) return api_failed("deixis_avatar_create", s, 0);
  }
  deixis_model_release(model); /* the avatar keeps it alive */
  deixis_avatar_joint_count(avatar, &joints);
  tip_joint = joint_index(avatar, joints, settings.user_hand == DEIXIS_HAND_LEFT ? "LeftHandIndex4" : "RightHandIndex4");
  head_joint = joint_index(avatar, joints, "Head");
  if (joints <= 0 || tip_joint < 0 || head_joint < 0) {
    fprintf(stderr, "c99_client: %d joints; RightHandIndex4 at %d, Head at %d\n", (int)joints, tip_joint, head_joint);
    return 1;
  }
  joint_local = (float*)malloc(sizeof(float) * 4 * (size_t)joints);
  joint_world_rot = (float*)malloc(sizeof(float) * 4 * (size_t)joints);
  joint_world_pos = (float*)malloc(sizeof(float) * 3 * (size_t)joints);
  if (!joint_local || !joint_world_rot || !joint_world_pos) return 1;

  if (argc == 4) {
    out = fopen(argv[3], "w");
    if (!out) {
      fprintf(stderr, "c99_client: cannot write %s\n", argv[3]);
      return 2;
    }
    for (i = 0; i < 46; ++i) fprintf(out, "%s%s", i ? "," : "", names[i]);
    fputc('\n', out);
  }

  for (row = 0; row < session.row_count; ++row) {
    float in[SESSION_COLUMNS];
    double got[OUT_COLUMNS];
    float y[21], ik_tip[3], ik_head[3];
    deixis_effectors e;
    deixis_status s;
    double time;
    for (i = 0; i < SESSION_COLUMNS; ++i) in[i] = (float)csv_table_at(&session, row, session_col[i]);
    /* As the CLI reads a session: quaternions normalised in double, then
     * rounded to float (the network's angle features are acos of near-unit
     * dot products, which turn a 1e-8 difference into 1e-5). */
    normalise_quaternion(&session, row, session_col + 4, in + 4);
    normalise_quaternion(&session, row, session_col + 11, in + 11);
    time = csv_table_at(&session, row, session_col[0]); /* the time stays double */
    s = deixis_avatar_step_frame(avatar, time, in + 1, in + 8, in + 15, in + 18, in + 21);
    if (s != DEIXIS_OK) {
      result = api_failed("deixis_avatar_step_frame", s, row);
      break;
    }
    memset(&e, 0, sizeof e);
    e.struct_size = sizeof e;
    s = deixis_avatar_pose_at(avatar, time, &e, joint_local, joint_world_rot, joint_world_pos, joints);
    if (s != DEIXIS_OK) {
      result = api_failed("deixis_avatar_pose_at", s, row);
      break;
    }
    s = deixis_avatar_latest_output(avatar, y, ik_tip, ik_head);
    if (s != DEIXIS_OK) {
      result = api_failed("deixis_avatar_latest_output", s, row);
      break;
    }
    if (e.network_frame != (uint64_t)row) {
      fprintf(stderr, "c99_client: row %lu: the pose comes from network frame %lu\n", (unsigned long)row,
              (unsigned long)e.network_frame);
      result = 1;
      break;
    }
    got[0] = frame_col >= 0 ? csv_table_at(&session, row, frame_col) : (double)row;
    got[1] = time;
    for (i = 0; i < 3; ++i) got[2 + i] = e.head_position[i];
    for (i = 0; i < 4; ++i) got[5 + i] = e.head_rotation[i];
    for (i = 0; i < 3; ++i) got[9 + i] = e.wrist_position[i];
    for (i = 0; i < 4; ++i) got[12 + i] = e.wrist_rotation[i];
    for (i = 0; i < 3; ++i) got[16 + i] = e.fingertip_position[i];
    for (i = 0; i < 21; ++i) got[19 + i] = y[i];
    for (i = 0; i < 3; ++i) got[40 + i] = ik_tip[i];
    for (i = 0; i < 3; ++i) got[43 + i] = ik_head[i];
    if (out) {
      for (i = 0; i < 46; ++i) fprintf(out, i ? ",%.7g" : "%.7g", got[i]);
      fputc('\n', out);
    }
    /* Every column against the CLI; the joints' world positions of the
     * fingertip and head against the CLI's IK columns. */
    for (i = 0; i < 46 + 6; ++i) {
      const double want = csv_table_at(&cli, row, cli_col[i < 46 ? i : 40 + (i - 46)]);
      const double have = i < 46 ? got[i]
                                 : i < 49 ? joint_world_pos[3 * tip_joint + (i - 46)]
                                          : joint_world_pos[3 * head_joint + (i - 49)];
      const double err = fabs(have - want);
      const double allowed = ABS_TOL + REL_TOL * fabs(want);
      ++compared;
      if (err / allowed > worst) worst = err / allowed;
      if (!(err <= allowed)) {
        if (mismatches < 10)
          fprintf(stderr, "c99_client: row %lu, %s: C API %.9g, CLI %.9g (difference %.3g)\n", (unsigned long)row,
                  i < 46 ? names[i] : names[i < 49 ? 46 : 47], have, want, err);
        ++mismatches;
      }
    }
  }
  if (out && fclose(out) != 0) {
    fprintf(stderr, "c99_client: cannot write %s\n", argv[3]);
    result = 2;
  }
  deixis_avatar_destroy(avatar);
  free(joint_local);
  free(joint_world_rot);
  free(joint_world_pos);
  csv_table_free(&session);
  csv_table_free(&cli);
  if (result) return result;
  printf("c99_client: %lu rows, %lu values compared, %lu outside |d| <= %g + %g |cli| (worst %.2f of the allowance)\n",
         (unsigned long)row, (unsigned long)compared, (unsigned long)mismatches, ABS_TOL, REL_TOL, worst);
  return mismatches ? 1 : 0;
}
