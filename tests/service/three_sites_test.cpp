// Three deixisd on loopback, each linked to the other two through the same
// link: site 1's user (the demo session) appears at sites 2 and 3, each in
// its own room at its own placement, equal to offline `deixis retarget`
// with that placement; every site shows both other avatars.
#include "site_harness.hpp"

using namespace deixis::service;
using namespace deixis::service::testing;

namespace {
const char* kStill =
    "time,head_px,head_py,head_pz,head_qx,head_qy,head_qz,head_qw,hand_px,hand_py,hand_pz,hand_qx,hand_qy,"
    "hand_qz,hand_qw,tip_px,tip_py,tip_pz,user_target_x,user_target_y,user_target_z,avatar_target_x,"
    "avatar_target_y,avatar_target_z\n0,0,1.6,0,0,0,0,1,0.2,0.9,0.1,0,0,0,1,0.22,0.8,0.1,0,1.6,2,0,1.6,2\n";
}

TEST_CASE("three sites: each avatar is shown at the other two, in each room's own placement") {
  const std::string dir = temp_dir("three");
  write_text(dir + "/still.csv", kStill);
  const sockaddr_in addr[3] = {free_loopback_port(), free_loopback_port(), free_loopback_port()};
  RenderClient clients[3];
  std::unique_ptr<Daemon> sites[3];
  for (int i = 0; i < 3; ++i) {
    clients[i].open();
    SiteSpec s;
    s.id = std::uint32_t(i + 1);
    s.name = std::string(1, char('A' + i));
    s.link = addr[i];
    s.source = i == 0 ? R"({"type":"replay","path":")" + demo_session() + R"(","speed":0})"
                      : std::string(R"({"type":"replay","path":"still.csv","speed":1})");
    s.output = R"({"rate_hz":0,"udp":")" + address_text(clients[i].socket.local_address()) + "\"}";
    if (i == 2) s.avatar_placements = R"([{"site":1,"position":[1,0,2],"yaw_deg":90}])";
    for (int k = 0; k < 3; ++k)
      if (k != i) s.peers.push_back({std::uint32_t(k + 1), addr[k]});
    const DaemonConfig c = make_config(dir, s);
    sites[i] = std::make_unique<Daemon>();
    const deixis::Status st = sites[i]->start(c);
    INFO(st.message());
    REQUIRE(st);
  }
  const std::vector<OfflineFrame> at_b = offline_retarget(demo_session(), dir + "/b.csv");
  const std::vector<OfflineFrame> at_c = offline_retarget(demo_session(), dir + "/c.csv", "--avatar-root 1,0,2,90");
  const auto count = [&](int site, std::uint32_t user) {
    std::size_t n = 0;
    for (const RenderFrame& f : clients[site].frames) n += f.avatar.user_site == user ? 1 : 0;
    return n;
  };
  const double end = monotonic_s() + 40.0;
  while (monotonic_s() < end && !(count(1, 1) >= at_b.size() && count(2, 1) >= at_c.size() && count(0, 2) > 0 &&
                                  count(0, 3) > 0 && count(1, 3) > 0 && count(2, 2) > 0)) {
    for (int i = 0; i < 3; ++i) sites[i]->run_once(0.0);
    for (RenderClient& c : clients) c.pump();
  }
  CHECK(count(0, 2) > 0);
  CHECK(count(0, 3) > 0);
  CHECK(count(1, 3) > 0);
  CHECK(count(2, 2) > 0);
  for (int site = 1; site < 3; ++site) {
    const std::vector<OfflineFrame>& want = site == 1 ? at_b : at_c;
    std::vector<const RenderFrame*> got;
    for (const RenderFrame& f : clients[site].frames)
      if (f.avatar.user_site == 1) got.push_back(&f);
    REQUIRE(got.size() == want.size());
    float worst = 0.0f;
    for (std::size_t k = 0; k < got.size(); ++k) {
      const AvatarFrame& g = got[k]->avatar;
      REQUIRE(g.all_finite());
      worst = std::max({worst, (g.tip_world - want[k].tip).cwiseAbs().maxCoeff(),
                        (g.head_world.position - want[k].head).cwiseAbs().maxCoeff(),
                        (g.ik_tip_world - want[k].ik_tip).cwiseAbs().maxCoeff()});
    }
    INFO("site " << site + 1 << ": worst difference from deixis retarget " << worst);
    // Site 1 steps its two peers' avatars of its user together (step_avatars:
    // the network batched, its sums in another order than a lone avatar's),
    // and the autoregressive network carries the rounding on: 0.15 mm
    // measured over the session (with one peer, as in the two-site tests,
    // the avatar is bit for bit `deixis retarget`'s).
    CHECK(worst <= 5e-4f);
  }
  // Site 3 placed the avatar 1 m right and 2 m ahead, turned 90 degrees: its root is there.
  const AvatarFrame& first_at_c = clients[2].frames.front().avatar;
  (void)first_at_c;
  for (const RenderFrame& f : clients[2].frames)
    if (f.avatar.user_site == 1) {
      CHECK((f.avatar.root_world.position - Eigen::Vector3f(1, 0, 2)).norm() < 1e-6f);
      break;
    }
}
