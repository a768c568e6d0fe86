/* The C API's structs as the C compiler lays them out, one line per field
 * ("struct field offset size") and one per struct ("struct sizeof size"):
 * the C# binding's Marshal.OffsetOf/SizeOf must give the same numbers
 * (csharp/DeixisTest.cs). */
#include <stddef.h>
#include <stdio.h>

#include "deixis.h"

#define FIELD(type, field) \
  printf("%s %s %lu %lu\n", #type, #field, (unsigned long)offsetof(type, field), (unsigned long)sizeof(((type*)0)->field))
#define SIZE(type) printf("%s sizeof %lu\n", #type, (unsigned long)sizeof(type))

int main(void) {
  SIZE(deixis_avatar_settings);
  FIELD(deixis_avatar_settings, struct_size);
  FIELD(deixis_avatar_settings, convention);
  FIELD(deixis_avatar_settings, user_height_m);
  FIELD(deixis_avatar_settings, avatar_height_m);
  FIELD(deixis_avatar_settings, user_hand);
  FIELD(deixis_avatar_settings, mode);
  FIELD(deixis_avatar_settings, calibrate_user_root);
  FIELD(deixis_avatar_settings, user_root);
  FIELD(deixis_avatar_settings, avatar_root);
  FIELD(deixis_avatar_settings, ik_solver);
  FIELD(deixis_avatar_settings, transition_frames);
  FIELD(deixis_avatar_settings, max_source_lag_s);

  SIZE(deixis_tracking);
  FIELD(deixis_tracking, struct_size);
  FIELD(deixis_tracking, has_head);
  FIELD(deixis_tracking, head_time_s);
  FIELD(deixis_tracking, head_position);
  FIELD(deixis_tracking, head_rotation);
  FIELD(deixis_tracking, has_wrist);
  FIELD(deixis_tracking, wrist_time_s);
  FIELD(deixis_tracking, wrist_position);
  FIELD(deixis_tracking, wrist_rotation);
  FIELD(deixis_tracking, has_fingertip);
  FIELD(deixis_tracking, fingertip_time_s);
  FIELD(deixis_tracking, fingertip_position);

  SIZE(deixis_effectors);
  FIELD(deixis_effectors, struct_size);
  FIELD(deixis_effectors, action);
  FIELD(deixis_effectors, time_s);
  FIELD(deixis_effectors, network_frame);
  FIELD(deixis_effectors, head_position);
  FIELD(deixis_effectors, head_rotation);
  FIELD(deixis_effectors, wrist_position);
  FIELD(deixis_effectors, wrist_rotation);
  FIELD(deixis_effectors, fingertip_position);
  return 0;
}
