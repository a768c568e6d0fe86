/* The installed C API: <deixis.h> and libdeixis, one frame. */
#include <deixis.h>
#include <stdio.h>

int main(void) {
  deixis_model* model = NULL;
  deixis_avatar* avatar = NULL;
  deixis_avatar_settings settings;
  deixis_effectors e;
  const float head[7] = {0.0f, 1.6f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f};
  const float wrist[7] = {0.2f, 1.25f, 0.25f, 0.0f, 0.0f, 0.0f, 1.0f};
  const float tip[3] = {0.25f, 1.2f, 0.4f}, user_target[3] = {0.5f, 1.0f, 1.5f}, avatar_target[3] = {-0.5f, 1.0f, 1.5f};
  if (deixis_abi_version() != DEIXIS_ABI_VERSION) return 1;
  if (deixis_model_load_default(&model) != DEIXIS_OK) return 1;
  deixis_avatar_settings_default(&settings);
  if (deixis_avatar_create(model, &settings, &avatar) != DEIXIS_OK) return 1;
  deixis_model_release(model); /* the avatar keeps its own reference */
  if (deixis_avatar_step_frame(avatar, 0.0, head, wrist, tip, user_target, avatar_target) != DEIXIS_OK) return 1;
  e.struct_size = sizeof e;
  if (deixis_avatar_pose_at(avatar, 0.0, &e, NULL, NULL, NULL, 0) != DEIXIS_OK) return 1;
  printf("C API %s: fingertip %.4f %.4f %.4f\n", deixis_version(), e.fingertip_position[0], e.fingertip_position[1],
         e.fingertip_position[2]);
  deixis_avatar_destroy(avatar);
  return 0;
}
