/* The C API example of the top-level README, verbatim below this comment:
 * built as C99 with -Wall -Wextra -Werror -pedantic and run by ctest (capi_readme_example_c). */
#include <deixis.h>  /* <prefix>/include; cc app.c $(pkg-config --cflags --libs deixis) */
#include <stdio.h>

int main(void) {
  deixis_model* model = NULL;
  deixis_avatar* avatar = NULL;
  deixis_avatar_settings settings;
  deixis_effectors pose = {.struct_size = sizeof(deixis_effectors)};
  const float head[7] = {0.0f, 1.6f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f};    /* x y z qx qy qz qw, user's room */
  const float wrist[7] = {0.22f, 1.3f, 0.35f, 0.0f, 0.0f, 0.0f, 1.0f};
  const float fingertip[3] = {0.22f, 1.3f, 0.5f};
  const float user_target[3] = {0.5f, 1.2f, 3.0f};    /* what the user points at, in the user's room */
  const float avatar_target[3] = {-1.0f, 1.0f, 2.5f}; /* the same object in the avatar's room */
  int frame;

  if (deixis_model_load_default(&model) != DEIXIS_OK) { /* or deixis_model_load_file(path, &model) */
    fprintf(stderr, "deixis: %s\n", deixis_last_error());
    return 1;
  }
  deixis_avatar_settings_default(&settings); /* model/Unity convention, 1.70 m, user root from the first head sample */
  settings.avatar_root[0] = 2.0f;            /* the avatar's eyes at (2, 1.6, -1), facing +x */
  settings.avatar_root[1] = 1.6f;
  settings.avatar_root[2] = -1.0f;
  settings.avatar_root[3] = 90.0f;
  if (deixis_avatar_create(model, &settings, &avatar) != DEIXIS_OK) {
    fprintf(stderr, "deixis: %s\n", deixis_last_error());
    return 1;
  }
  deixis_model_release(model); /* the avatar keeps it alive */

  for (frame = 0; frame < 90; ++frame) { /* any rate; here 90 Hz */
    const double t = frame / 90.0;
    if (deixis_avatar_step_frame(avatar, t, head, wrist, fingertip, user_target, avatar_target) < 0)
      fprintf(stderr, "sample dropped: %s\n", deixis_last_error());
    if (deixis_avatar_pose_at(avatar, t, &pose, NULL, NULL, NULL, 0) == DEIXIS_OK && frame == 89)
      printf("avatar fingertip at %.3f %.3f %.3f\n", pose.fingertip_position[0], pose.fingertip_position[1],
             pose.fingertip_position[2]);
  }
  deixis_avatar_destroy(avatar);
  return 0;
}
