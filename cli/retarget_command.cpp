// `deixis retarget [options] SESSION.csv`: retargets a tracked session to the
// avatar and writes the avatar's motion as CSV. Streams: one session row is
// read, retargeted and written at a time, so memory does not grow with the
// session (--html excepted: the report inlines the files). All outputs are
// committed together at the end (output_files.hpp).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "../ik/bvh_writer.hpp"
#include "../ik/skeleton_json.hpp"
#include "../io/file_io.hpp"
#include "../pipeline/avatar.hpp"
#include "../pipeline/convention_map.hpp"
#include "../pipeline/network_frame.hpp"
#include "../scene/room_json.hpp"
#include "../scene/target_inference.hpp"
#ifdef DEIXIS_HAVE_VIEWER
#include "../viewer/report.hpp"
#endif
#include "bvh_stream.hpp"
#include "output_files.hpp"
#include "session_csv.hpp"

namespace {

void print_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: deixis retarget [options] SESSION.csv\n"
               "Retargets the user's deictic motion in SESSION.csv (30 fps, model convention: left-handed,\n"
               "y up, z forward, metres) to the avatar, and writes the avatar's motion as CSV.\n"
               "options:\n"
               "  --weights FILE          weights, JSON or binary (default: the built-in model)\n"
               "  --user-height M         the user's height in metres (default 1.70)\n"
               "  --avatar-height M       the avatar's height (default: the user's)\n"
               "  --user-root x,y,z,yaw   the user's root in their room, yaw in degrees\n"
               "                          (default: the first frame's head position and heading)\n"
               "  --avatar-root x,y,z,yaw the avatar's root in its room (default 0,0,0,0)\n"
               "  --mode pointing|touching|auto  (default auto: touching within 0.8 m x scale)\n"
               "  --handedness right|left the user's pointing hand (default right)\n"
               "  --out FILE              output CSV (default, or -: standard output, row by row)\n"
               "  --skeleton FILE         the avatar's skeleton (JSON, ik/README.md; default: the built-in\n"
               "                          adult skeleton at the avatar's height)\n"
               "  --ik ccd|fabrik         the IK solver for the upper body (default ccd)\n"
               "  --bvh FILE              also write the solved upper body as BVH (30 fps, avatar's room)\n"
               "  --user-room FILE        the user's room (scene/README.md); with --avatar-room, the targets are\n"
               "                          inferred from the motion when the session has no target columns\n"
               "  --avatar-room FILE      the avatar's room, its objects corresponding to the user's\n"
               "  --infer-targets         infer the targets even where the session has target columns\n"
               "  --transition-frames N   a target switch glides over N frames (default 15, or 0 with inferred\n"
               "                          targets; 0: a step, as the official code feeds it)\n"
               "  --html FILE             also write a self-contained HTML report (the viewer with the session,\n"
               "                          the avatar's motion and its skeleton inside; opens in any browser)\n"
               "  --bvh-axes model|right-handed  the BVH's coordinates: the CSV's (default; left-handed, so\n"
               "                          right-handed tools such as Blender show a mirror image) or\n"
               "                          right-handed y-up with z negated (the right arm stays right)\n"
               "Yaw turns about +y; yaw 0 faces +z, yaw 90 faces +x.\n"
               "Outputs are written to temporaries beside them and renamed only when the whole session has\n"
               "succeeded; an output that is an input or another output is refused (README.md).\n");
}

int fail(const std::string& message) {
  std::fprintf(stderr, "deixis retarget: %s\n", message.c_str());
  return 2;
}

bool parse_root(const std::string& text, deixis::RootPlacement& root) {
  double v[4];
  std::size_t start = 0;
  for (int k = 0; k < 4; ++k) {
    const std::size_t comma = text.find(',', start);
    if ((k < 3) == (comma == std::string::npos)) return false;
    const std::string cell = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!deixis::cli::parse_number(cell, v[k]) || !std::isfinite(v[k]) || std::abs(v[k]) > deixis::cli::kMaxCoordinate)
      return false;
    start = comma + 1;
  }
  root.position = Eigen::Vector3f(float(v[0]), float(v[1]), float(v[2]));
  root.yaw_deg = float(v[3]);
  return true;
}

bool parse_height(const std::string& text, float& out) {
  double v;
  if (!deixis::cli::parse_number(text, v) || !(v >= 0.5 && v <= 2.5)) return false;
  out = float(v);
  return true;
}

/// The most of a session --html inlines. The report holds the session, the
/// output CSV and the BVH in memory and builds the page there: about 22x the
/// session's size at its peak (README.md, "deixis retarget"), 180 MB here.
constexpr std::size_t kMaxReportSessionBytes = std::size_t(8) << 20;

// The HTML report's text: the viewer with the session, the output and the BVH inlined.
deixis::Result<std::string> report_text(const std::string& html_path, const std::string& session_path,
                                        std::string session_csv, std::string output_csv, std::string bvh,
                                        const std::string& bvh_path, const std::string& user_room_path,
                                        const std::string& avatar_room_path, double user_yaw_deg,
                                        double avatar_yaw_deg) {
  deixis::Result<std::string> r;
#ifdef DEIXIS_HAVE_VIEWER
  deixis::ReportInputs in;
  in.user_root_yaw_deg = user_yaw_deg;
  in.avatar_root_yaw_deg = avatar_yaw_deg;
  if (!user_room_path.empty()) {
    if (deixis::Status s = deixis::read_file(user_room_path, in.user_room_json); !s) return {{}, s};
    if (deixis::Status s = deixis::read_file(avatar_room_path, in.avatar_room_json); !s) return {{}, s};
    in.user_room_name = user_room_path.substr(user_room_path.find_last_of('/') + 1);
    in.avatar_room_name = avatar_room_path.substr(avatar_room_path.find_last_of('/') + 1);
  }
  in.session_csv = std::move(session_csv);
  in.session_name = session_path == "-" ? "session.csv" : session_path.substr(session_path.find_last_of('/') + 1);
  in.output_csv = std::move(output_csv);
  in.output_name = "avatar.csv";
  if (!bvh_path.empty()) {
    in.bvh = std::move(bvh);
    in.bvh_name = bvh_path.substr(bvh_path.find_last_of('/') + 1);
  }
  r = deixis::html_report(in);
  if (!r) r.status = r.status.prefixed(html_path + ": ");
#else
  (void)session_path;
  (void)session_csv;
  (void)output_csv;
  (void)bvh;
  (void)bvh_path;
  (void)user_room_path;
  (void)avatar_room_path;
  (void)user_yaw_deg;
  (void)avatar_yaw_deg;
  r.status = deixis::Status::error(html_path + ": this build of deixis has no viewer (viewer/ was not built)");
#endif
  return r;
}

}  // namespace

int run_retarget(int argc, char** argv) {
  std::string weights_path, out_path, session_path, skeleton_path, bvh_path, html_path, user_room_path,
      avatar_room_path;
  bool infer_targets = false;
  int transition_frames = -1;  // -1: the default (15; 0 with inferred targets, scene/README.md "Proof")
  deixis::ik::BvhOptions bvh_options;
  deixis::IkSolver ik_solver = deixis::IkSolver::ccd;  // the more robust of the two (ik/README.md)
  std::string user_root_text, avatar_root_text = "0,0,0,0";
  bool avatar_root_given = false;
  float user_height = deixis::kTrainingHeightMetres, avatar_height = -1.0f;
  deixis::ActionMode mode = deixis::ActionMode::automatic;
  deixis::Hand hand = deixis::Hand::right;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&](std::string& dst) {
      if (i + 1 >= argc) return false;
      dst = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      print_usage(stdout);
      return 0;
    } else if (a == "--weights") {
      if (!value(weights_path)) return fail("--weights needs a file");
    } else if (a == "--out") {
      if (!value(out_path)) return fail("--out needs a file");
    } else if (a == "--skeleton") {
      if (!value(skeleton_path)) return fail("--skeleton needs a file");
    } else if (a == "--bvh") {
      if (!value(bvh_path)) return fail("--bvh needs a file");
    } else if (a == "--user-room") {
      if (!value(user_room_path)) return fail("--user-room needs a file");
    } else if (a == "--avatar-room") {
      if (!value(avatar_room_path)) return fail("--avatar-room needs a file");
    } else if (a == "--infer-targets") {
      infer_targets = true;
    } else if (a == "--transition-frames") {
      double n = 0;
      if (!value(v) || !deixis::cli::parse_number(v, n) || n != std::floor(n) || n < 0 || n > 300)
        return fail("--transition-frames needs a whole number of frames, 0 to 300");
      transition_frames = static_cast<int>(n);
    } else if (a == "--html") {
      if (!value(html_path)) return fail("--html needs a file");
    } else if (a == "--bvh-axes") {
      if (!value(v)) return fail("--bvh-axes needs model or right-handed");
      if (v == "model") bvh_options.axes = deixis::ik::BvhAxes::model;
      else if (v == "right-handed") bvh_options.axes = deixis::ik::BvhAxes::right_handed;
      else return fail("--bvh-axes: '" + v + "' is neither model nor right-handed");
    } else if (a == "--ik") {
      if (!value(v)) return fail("--ik needs fabrik or ccd");
      if (v == "fabrik") ik_solver = deixis::IkSolver::fabrik;
      else if (v == "ccd") ik_solver = deixis::IkSolver::ccd;
      else return fail("--ik '" + v + "': use fabrik or ccd");
    } else if (a == "--user-height") {
      if (!value(v) || !parse_height(v, user_height)) return fail("--user-height needs metres between 0.5 and 2.5");
    } else if (a == "--avatar-height") {
      if (!value(v) || !parse_height(v, avatar_height)) return fail("--avatar-height needs metres between 0.5 and 2.5");
    } else if (a == "--user-root") {
      if (!value(user_root_text)) return fail("--user-root needs x,y,z,yaw_deg");
    } else if (a == "--avatar-root") {
      if (!value(avatar_root_text)) return fail("--avatar-root needs x,y,z,yaw_deg");
      avatar_root_given = true;
    } else if (a == "--mode") {
      if (!value(v)) return fail("--mode needs pointing, touching or auto");
      if (v == "pointing") mode = deixis::ActionMode::pointing;
      else if (v == "touching") mode = deixis::ActionMode::touching;
      else if (v == "auto") mode = deixis::ActionMode::automatic;
      else return fail("--mode '" + v + "': use pointing, touching or auto");
    } else if (a == "--handedness") {
      if (!value(v)) return fail("--handedness needs right or left");
      if (v == "right") hand = deixis::Hand::right;
      else if (v == "left") hand = deixis::Hand::left;
      else return fail("--handedness '" + v + "': use right or left");
    } else if (a.size() > 1 && a[0] == '-' && a != "-") {
      return fail("unknown option '" + a + "' (see --help)");
    } else if (session_path.empty()) {
      session_path = a;
    } else {
      return fail("more than one session file given");
    }
  }
  if (session_path.empty()) {
    print_usage(stderr);
    return 2;
  }
  if (avatar_height < 0.0f) avatar_height = user_height;
  if (out_path.empty()) out_path = "-";
  if (bvh_path == "-" || html_path == "-")
    return fail("only --out can be standard output (-); give --bvh and --html a file");

  // Before anything is read or written: no output may be an input or another output.
  {
    std::vector<deixis::cli::NamedPath> inputs = {{"the session", session_path}};
    if (!weights_path.empty()) inputs.push_back({"--weights", weights_path});
    if (!skeleton_path.empty()) inputs.push_back({"--skeleton", skeleton_path});
    if (!user_room_path.empty()) inputs.push_back({"--user-room", user_room_path});
    if (!avatar_room_path.empty()) inputs.push_back({"--avatar-room", avatar_room_path});
    std::vector<deixis::cli::NamedPath> outputs = {{"--out", out_path}};
    if (!bvh_path.empty()) outputs.push_back({"--bvh", bvh_path});
    if (!html_path.empty()) outputs.push_back({"--html", html_path});
    if (const deixis::Status s = deixis::cli::check_outputs(inputs, outputs); !s) return fail(s.message());
  }

  if (!html_path.empty()) {
    // Refused before any work (from a pipe, the limit is met while reading).
    struct stat st {};
    const int got = session_path == "-" ? ::fstat(0, &st) : ::stat(session_path.c_str(), &st);
    if (got == 0 && S_ISREG(st.st_mode) &&
        static_cast<unsigned long long>(st.st_size) > kMaxReportSessionBytes)
      return fail("--html: the session " + session_path + " has " + std::to_string(st.st_size) +
                  " bytes; the report inlines it and takes at most " + std::to_string(kMaxReportSessionBytes) +
                  " (8 MiB, about 43,000 rows): leave out --html, or split the session");
  }

  deixis::Result<std::shared_ptr<const deixis::ModelWeights>> model;
  if (weights_path.empty()) {
    model.value = deixis::default_model();
    if (!model.value) return fail("this build has no built-in weights; pass --weights FILE");
  } else {
    model = deixis::load_model_file(weights_path);
    if (!model) return fail(model.status.message());
  }

  if (user_room_path.empty() != avatar_room_path.empty())
    return fail("--user-room and --avatar-room go together (the targets need both rooms)");
  if (infer_targets && user_room_path.empty()) return fail("--infer-targets needs --user-room and --avatar-room");
  const bool have_rooms = !user_room_path.empty();
  deixis::scene::Room user_room, avatar_room;
  if (have_rooms) {
    auto u = deixis::scene::load_room(user_room_path);
    if (!u) return fail(u.status.message());
    auto r = deixis::scene::load_room(avatar_room_path);
    if (!r) return fail(r.status.message());
    user_room = std::move(u.value);
    avatar_room = std::move(r.value);
  }

  // The session is read row by row below; --html keeps a copy of its text for the report.
  std::string session_text;
  deixis::cli::SessionReader session;
  if (const deixis::Status s = session.open(session_path, !have_rooms, html_path.empty() ? nullptr : &session_text,
                                            kMaxReportSessionBytes);
      !s)
    return fail(s.message());
  deixis::cli::SessionFrame first;
  if (!session.next(first)) return fail(session.status().message());
  const bool inferring = have_rooms && (infer_targets || !session.has_targets());

  deixis::AvatarSettings settings;  // the session is in the model's convention
  settings.user_height_m = user_height;
  settings.avatar_height_m = avatar_height;
  settings.user_hand = hand;
  settings.mode = mode;
  settings.ik_solver = ik_solver;
  // Inferred targets arrive after the motion starts; a glide would delay them further.
  settings.transition_frames = transition_frames >= 0 ? transition_frames : inferring ? 0 : settings.transition_frames;
  // Roots: the options, else the rooms' placements, else the first frame's
  // head (the user) and the origin (the avatar).
  const auto placement = [](const deixis::RootFrame& r) {
    deixis::RootPlacement p;
    p.position = r.origin_world;
    p.yaw_deg = r.yaw / deixis::kRadiansPerDegree;
    return p;
  };
  settings.calibrate_user_root = user_root_text.empty() && !have_rooms;
  if (!user_root_text.empty()) {
    if (!parse_root(user_root_text, settings.user_root))
      return fail("--user-root '" + user_root_text + "': expected x,y,z,yaw_deg");
  } else if (have_rooms) {
    settings.user_root = placement(user_room.placement_world);
  }
  if (avatar_root_given || !have_rooms) {
    if (!parse_root(avatar_root_text, settings.avatar_root))
      return fail("--avatar-root '" + avatar_root_text + "': expected x,y,z,yaw_deg");
  } else {
    settings.avatar_root = placement(avatar_room.placement_world);
  }
  deixis::scene::TargetInference inference;
  if (have_rooms) {
    // The inference places the people where the avatar settings do (options override the rooms).
    user_room.placement_world = deixis::root_to_model(settings.user_root, deixis::Convention::model);
    avatar_room.placement_world = deixis::root_to_model(settings.avatar_root, deixis::Convention::model);
    deixis::scene::InferenceSettings is;
    is.hand = hand;
    is.user_scale = deixis::scale_from_height(user_height);
    if (const deixis::Status s = inference.configure(is, user_room, avatar_room); !s) return fail(s.message());
  }
  std::unique_ptr<deixis::ik::Skeleton> skeleton;
  std::string error;
  if (!skeleton_path.empty()) {
    skeleton = std::make_unique<deixis::ik::Skeleton>();
    if (!deixis::ik::load_skeleton_json(skeleton_path, *skeleton, error)) return fail(error);
  }
  auto created = deixis::Avatar::create(model.value, settings, skeleton.get());
  if (!created) return fail("the options give an impossible setup: " + created.status.message());
  deixis::Avatar& avatar = *created.value;
  // The avatar's skeleton as the IK solves it (the built-in one at the
  // avatar's height, pointing with the user's hand, unless --skeleton).
  const deixis::ik::Skeleton& solved = avatar.skeleton();

  // Every output goes to its temporary now; all are renamed at the very end.
  deixis::cli::remove_temporaries_on_signals();
  // --html keeps copies of the CSV and the BVH for the report.
  std::string output_text, bvh_text;
  deixis::cli::OutputFile out, bvh, html;
  if (const deixis::Status s = out.open(out_path, html_path.empty() ? nullptr : &output_text); !s) return fail(s.message());
  deixis::cli::BvhStream bvh_stream;
  std::size_t bvh_count_offset = 0;
  std::string line;
  line.reserve(4096);
  if (!bvh_path.empty()) {
    if (const deixis::Status s = bvh.open(bvh_path, html_path.empty() ? nullptr : &bvh_text); !s) return fail(s.message());
    if (!bvh_stream.begin(solved, bvh_options, 1.0 / settings.network_rate_hz, line, bvh_count_offset, error))
      return fail(bvh_path + ": " + error);
    bvh.write(line);
  }
  if (!html_path.empty())
    if (const deixis::Status s = html.open(html_path); !s) return fail(s.message());

  line = "frame,time,head_px,head_py,head_pz,head_qx,head_qy,head_qz,head_qw,"
         "hand_px,hand_py,hand_pz,hand_qx,hand_qy,hand_qz,hand_qw,tip_px,tip_py,tip_pz";
  for (int k = 0; k < deixis::kOutputs; ++k) line += ",y" + std::to_string(k);
  line += ",ik_tip_px,ik_tip_py,ik_tip_pz,ik_head_px,ik_head_py,ik_head_pz";
  if (inferring) line += ",target_user_id,target_avatar_id,target_action,target_confidence";
  line += "\n";
  out.write(line);

  std::uint64_t written = 0, last_serial = 0;
  const long first_frame_number = first.frame;
  deixis::cli::SessionFrame f = first;
  std::string bvh_line;
  bvh_line.reserve(4096);
  char number[32];
  do {
    // One row of the session: all three sources at the row's time. At
    // 30 fps each row is one network frame; other rates are resampled.
    deixis::TrackingInput in;
    in.has_head = in.has_wrist = in.has_fingertip = true;
    in.head_time_s = in.wrist_time_s = in.fingertip_time_s = f.time;
    in.head_world = deixis::Pose{f.user.head_position, f.user.head_rotation};
    in.wrist_world = deixis::Pose{f.user.hand_position, f.user.hand_rotation};
    in.fingertip_world = f.user.fingertip_position;
    Eigen::Vector3f user_target = f.user_target_world, avatar_target = f.avatar_target_world;
    const deixis::scene::InferredTarget* inferred = nullptr;
    if (inferring) {
      inferred = &inference.update(f.time, in.head_world, in.fingertip_world);
      user_target = inferred->user_target_world;
      avatar_target = inferred->avatar_target_world;
    }
    const deixis::AvatarStatus status = avatar.step(in, user_target, avatar_target);
    if (status == deixis::AvatarStatus::ik_failed)
      return fail(session_path + ": frame " + std::to_string(f.frame) + ": IK could not pose the avatar");
    if (status != deixis::AvatarStatus::ok && status != deixis::AvatarStatus::source_held)
      return fail(session_path + ": frame " + std::to_string(f.frame) + ": refused (" +
                  deixis::avatar_status_name(status) + ")");
    // The newest network frame, if this row made one (at 30 fps every row
    // does; at higher rates some rows do; a row after a gap may make several,
    // of which the newest is written).
    const deixis::NetworkFrame& latest = avatar.latest_frame();
    if (latest.serial == last_serial) continue;
    last_serial = latest.serial;
    ++written;
    const deixis::AvatarEffectors& e = latest.effectors;
    if (!bvh_path.empty()) {
      if (!bvh_stream.frame(latest.pose, bvh_line, error)) return fail(bvh_path + ": " + error);
      bvh.write(bvh_line);
    }
    const bool on_row = std::abs(latest.time_s - f.time) <= 1e-4;
    std::snprintf(number, sizeof number, "%ld",
                  on_row ? f.frame : first_frame_number + static_cast<long>(latest.index));
    line = number;
    deixis::cli::append_cell(line, on_row ? f.time : latest.time_s);
    const auto write_pose = [&](const Eigen::Vector3f& p, const Eigen::Quaternionf& q) {
      for (int k = 0; k < 3; ++k) deixis::cli::append_cell(line, p(k));
      deixis::cli::append_cell(line, q.x());
      deixis::cli::append_cell(line, q.y());
      deixis::cli::append_cell(line, q.z());
      deixis::cli::append_cell(line, q.w());
    };
    write_pose(e.head_position_world, e.head_rotation_world);
    write_pose(e.hand_position_world, e.hand_rotation_world);
    for (int k = 0; k < 3; ++k) deixis::cli::append_cell(line, e.fingertip_position_world(k));
    for (int k = 0; k < deixis::kOutputs; ++k) deixis::cli::append_cell(line, e.y(k));
    for (int k = 0; k < 3; ++k)
      deixis::cli::append_cell(line, latest.pose.position_world[static_cast<std::size_t>(solved.tip)](k));
    for (int k = 0; k < 3; ++k)
      deixis::cli::append_cell(line, latest.pose.position_world[static_cast<std::size_t>(solved.head)](k));
    if (inferred) {
      line += ",";
      line += inferred->has_target ? inferred->user_object_id : "";
      line += ",";
      line += inferred->has_target ? inferred->avatar_object_id : "";
      line += inferred->action == deixis::DeicticAction::touching ? ",touching" : ",pointing";
      deixis::cli::append_cell(line, inferred->confidence);
    }
    line += "\n";
    out.write(line);
    if (out.failed() || bvh.failed()) break;  // finish() below says why; no point in the rest
  } while (session.next(f));
  if (!session.status()) return fail(session.status().message());

  if (!bvh_path.empty()) {
    const std::string count = deixis::cli::BvhStream::count_field(bvh_stream.frames());
    bvh.patch(bvh_count_offset, count.data(), count.size());
  }
  if (!html_path.empty()) {
    // The roots as the avatar used them: the user's calibrated from the first head sample unless given.
    const double user_yaw = settings.calibrate_user_root
                                ? deixis::calibrate_root(first.user.head_position, first.user.head_rotation).yaw /
                                      deixis::kRadiansPerDegree
                                : settings.user_root.yaw_deg;
    // The report needs the files complete: finish them first (their copies are final then).
    if (const deixis::Status s = out.finish(); !s) return fail(s.message());
    if (!bvh_path.empty())
      if (const deixis::Status s = bvh.finish(); !s) return fail(s.message());
    auto report = report_text(html_path, session_path, std::move(session_text), std::move(output_text),
                              std::move(bvh_text), bvh_path, user_room_path, avatar_room_path, user_yaw,
                              settings.avatar_root.yaw_deg);
    if (!report) return fail(report.status.message());
    html.write(report.value);
    if (const deixis::Status s = html.finish(); !s) return fail(s.message());
  } else {
    if (const deixis::Status s = out.finish(); !s) return fail(s.message());
    if (!bvh_path.empty())
      if (const deixis::Status s = bvh.finish(); !s) return fail(s.message());
  }
  // Everything is complete and on disk: only now do the targets change.
  for (deixis::cli::OutputFile* o : {&out, &bvh, &html}) {
    if (o->path().empty()) continue;
    if (const deixis::Status s = o->publish(); !s) return fail(s.message());
  }
  std::fprintf(stderr, "deixis retarget: %zu frames -> %s%s%s%s%s (weights: %s)\n", static_cast<std::size_t>(written),
               out_path == "-" ? "standard output" : out_path.c_str(), bvh_path.empty() ? "" : ", ", bvh_path.c_str(),
               html_path.empty() ? "" : ", ", html_path.c_str(),
               weights_path.empty() ? "built-in default" : weights_path.c_str());
  if (!html_path.empty()) std::fprintf(stderr, "deixis retarget: open %s in a browser to see the user and the avatar\n", html_path.c_str());
  return 0;
}
