#pragma once
// The self-contained HTML report: one file with the viewer (viewer/src,
// three.js, bundled at build time) and the session's files inlined, which a
// person opens in any browser with no network access. `deixis retarget
// --html FILE` calls this.
#include <optional>
#include <string>

#include "../io/status.hpp"

namespace deixis {

/// The texts to inline, as read from their files (the caller owns and keeps
/// them; they are copied into the report). Every file is optional, but the
/// session CSV or the output CSV must be given. The viewer checks the
/// contents and shows a clear error for a damaged file; this function only
/// embeds them.
struct ReportInputs {
  std::string title;                 ///< shown as the page's title; empty: from the file names
  std::string session_csv;           ///< the session CSV (`deixis retarget`'s input), model convention
  std::string session_name = "session.csv";
  std::string output_csv;            ///< `deixis retarget --out`'s CSV (the avatar's room)
  std::string output_name = "output.csv";
  std::string bvh;                   ///< `--bvh` output; optional
  std::string bvh_name = "avatar.bvh";
  std::string user_room_json;        ///< room description, format "deixis-room" (scene/README.md); optional
  std::string user_room_name = "user-room.json";
  std::string avatar_room_json;      ///< the avatar's room; optional
  std::string avatar_room_name = "avatar-room.json";
  /// The roots' yaw (degrees about +y, 0 facing +z) for the ray errors HE and
  /// VE, as given to `deixis retarget --user-root/--avatar-root`. Unset: the
  /// room's placement, else the CLI's defaults (the user's first head
  /// heading; the avatar 0).
  std::optional<double> user_root_yaw_deg;
  std::optional<double> avatar_root_yaw_deg;
};

/// True when this build carries the viewer's bundle (node and npm were found
/// when it was configured).
bool html_report_available();

/// Writes the report to `path` atomically (io/file_io.hpp): on failure any
/// earlier file at `path` is left as it was. Fails, naming the reason, when
/// the build has no viewer bundle, when neither CSV is given, or when the file
/// cannot be written.
Status write_html_report(const std::string& path, const ReportInputs& in);

/// The report's HTML as a string (what write_html_report writes).
Result<std::string> html_report(const ReportInputs& in);

}  // namespace deixis
