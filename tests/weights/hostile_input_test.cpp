// Hostile weights files (issue 15): numbers beyond a double or a float,
// version numbers that would wrap, control bytes in names, nesting, a
// directory, an oversized file; each error is asserted by its text, and the
// command line refuses them with exit status 2, leaving its output alone.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include "io/file_io.hpp"
#include "support/random_model.hpp"
#include "weights/binary_format.hpp"
#include "weights/json_format.hpp"
#include "weights/load.hpp"

using namespace deixis;
using namespace deixis::weights;

namespace {

std::string temp_path(const std::string& name) { return std::string(DEIXIS_BINARY_DIR) + "/tests/hostile-" + name; }

void write(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

std::string refusal(const LoadResult& r) {
  CHECK_FALSE(r);
  CHECK(r.model == nullptr);
  CHECK_FALSE(r.status());
  CHECK(r.status().message() == r.error);
  for (unsigned char c : r.error) CHECK((c >= 0x20 && c < 0x7f));  // printable
  return r.error;
}

// The text of a valid model with one edit to its first tensor's data.
std::string with_first_value(const std::string& value) {
  std::string text = json_weights_text(*testing::random_model(7));
  const std::size_t at = text.find("\"data\": [") + 9;
  const std::size_t comma = text.find(',', at);
  return text.substr(0, at) + value + text.substr(comma);
}

}  // namespace

TEST_CASE("JSON weights: numbers beyond a double or a float are out of range, not a crash", "[weights][hostile]") {
  CHECK(refusal(parse_json_weights("{\"about\": 1e400}", "a.json")) ==
        "a.json: line 1, column 15: number 1e400 is out of range (beyond +-1.8e308, the largest double)");
  const std::string in_tensor = refusal(parse_json_weights(with_first_value("1e309"), "t.json"));
  CHECK(in_tensor.find("t.json: line ") == 0);
  CHECK(in_tensor.find(": number 1e309 is out of range") != std::string::npos);
  // Within a double but not a float: converting would be undefined behaviour.
  CHECK(refusal(parse_json_weights(with_first_value("-1e39"), "f.json")) ==
        "f.json: tensors[0] ('gating_network.gru.weight_ih_l0') data[0] = -1e+39 is out of range for a 32-bit float "
        "(beyond +-3.4e38)");
  // The largest float itself is a value (then refused by nothing but its use).
  CHECK(parse_json_weights(with_first_value("3.0e38"), "ok.json"));
}

TEST_CASE("JSON weights: versions and sizes are compared whole, never wrapped", "[weights][hostile]") {
  const std::string text = json_weights_text(*testing::random_model(8));
  auto doc = nlohmann::json::parse(text);
  const auto with = [&](auto edit) {
    auto d = doc;
    edit(d);
    return parse_json_weights(d.dump(), "v.json");
  };
  // 2^32 + 1 would be 1 in 32 bits.
  CHECK(refusal(with([](auto& d) { d["version"] = 4294967297ull; })) ==
        "v.json: \"version\" is 4294967297, this build reads 1");
  CHECK(refusal(with([](auto& d) { d["version"] = 18446744073709551615ull; })) ==
        "v.json: \"version\" is 18446744073709551615, this build reads 1");
  CHECK(refusal(with([](auto& d) { d["version"] = 1.0; })) == "v.json: \"version\" is 1.0, this build reads 1");
  CHECK(refusal(with([](auto& d) { d["architecture"]["experts"] = 4294967302ull; })) ==
        "v.json: architecture.experts = 4294967302, this network has 6");
  CHECK(refusal(with([](auto& d) { d["parameter_count"] = 4294977824ull; })) ==
        "v.json: \"parameter_count\" is 4294977824, the network has 10528");
  CHECK(refusal(with([](auto& d) { d["tensors"][0]["shape"][0] = 18446744073709551615ull; })) ==
        "v.json: tensors[0] ('gating_network.gru.weight_ih_l0') shape[0] = 18446744073709551615 is not a dimension "
        "(1 to 4096)");
  CHECK(refusal(with([](auto& d) { d["tensors"][0]["shape"][1] = -3; })) ==
        "v.json: tensors[0] ('gating_network.gru.weight_ih_l0') shape[1] = -3 is not a dimension (1 to 4096)");
  CHECK(refusal(with([](auto& d) { d["tensors"][0]["shape"] = nlohmann::json::array(); })) ==
        "v.json: tensors[0] ('gating_network.gru.weight_ih_l0') has a \"shape\" of rank 0 (1 to 3)");
}

TEST_CASE("JSON weights: strict keys and types, printable names", "[weights][hostile]") {
  const std::string text = json_weights_text(*testing::random_model(9));
  auto doc = nlohmann::json::parse(text);
  const auto with = [&](auto edit) {
    auto d = doc;
    edit(d);
    return parse_json_weights(d.dump(), "k.json");
  };
  CHECK(refusal(with([](auto& d) { d["\x1b[2Jabout"] = "x"; })) == "k.json: unknown key '\\x1b[2Jabout'");
  CHECK(refusal(with([](auto& d) { d["about"] = 5; })) == "k.json: \"about\" must be a string (free text)");
  CHECK(refusal(with([](auto& d) { d["provenance"] = "x"; })) == "k.json: \"provenance\" must be an object");
  CHECK(refusal(with([](auto& d) { d["architecture"]["expertz"] = 6; })) ==
        "k.json: architecture has an unknown field 'expertz'");
  CHECK(refusal(with([](auto& d) { d["tensors"][1]["dtype"] = "f32"; })) ==
        "k.json: tensors[1] ('gating_network.gru.weight_hh_l0') has an unknown key 'dtype' (name, shape, data)");
  CHECK(refusal(with([](auto& d) { d["tensors"][1]["name"] = "bell\x07"; })) ==
        "k.json: unknown tensor 'bell\\x07' (not part of this network)");
  // Duplicate keys and depth are named with their place.
  CHECK(refusal(parse_json_weights("{\n  \"format\": 1,\n  \"format\": 2}", "d.json")) ==
        "d.json: line 3, column 10: duplicate key 'format'");
  CHECK(refusal(parse_json_weights("{\"provenance\": [[[[[[[[[]]]]]]]]]}", "n.json")) ==
        "n.json: line 1, column 23: nested deeper than 8 levels");
}

TEST_CASE("binary weights: control bytes in a tensor name are escaped; bad ranks give the byte", "[weights][hostile]") {
  auto img = binary_weights_image(*testing::random_model(10));
  auto reseal = [](std::vector<unsigned char>& b) {
    const std::uint32_t crc = crc32(b.data(), b.size() - 4);
    for (int k = 0; k < 4; ++k) b[b.size() - 4 + static_cast<std::size_t>(k)] = static_cast<unsigned char>(crc >> (8 * k));
  };
  auto bad = img;
  bad[58] = 0x1b;  // first byte of the first name (after its u16 length at 56)
  reseal(bad);
  CHECK(refusal(parse_binary_weights(bad.data(), bad.size(), "b.bin")) ==
        "b.bin: unknown tensor '\\x1bating_network.gru.weight_ih_l0' (not part of this network)");
  bad = img;
  const std::size_t rank_at = 58 + 31;
  bad[rank_at] = 9;
  reseal(bad);
  CHECK(refusal(parse_binary_weights(bad.data(), bad.size(), "b.bin")) ==
        "b.bin: tensor 'gating_network.gru.weight_ih_l0' has rank 9 at byte " + std::to_string(rank_at) + " (1 to 3)");
  bad = img;
  bad[rank_at + 1 + 3] = 0x80;  // the first dimension becomes 18 + 2^31
  reseal(bad);
  CHECK(refusal(parse_binary_weights(bad.data(), bad.size(), "b.bin")) ==
        "b.bin: tensor 'gating_network.gru.weight_ih_l0' has dimension 2147483666 at byte " +
            std::to_string(rank_at + 1) + " (1 to 4096)");
  bad = img;
  bad[8] = 1;
  bad[11] = 1;  // version 2^24 + 1
  CHECK(refusal(parse_binary_weights(bad.data(), bad.size(), "b.bin")) ==
        "b.bin: format version 16777217, this build reads version 1");
}

TEST_CASE("weights files: a directory, an oversized file, and the command line's exit status", "[weights][hostile]") {
  const std::string dir = temp_path("dir.weights");
  ::mkdir(dir.c_str(), 0755);
  CHECK(refusal(load_weights_file(dir)) == dir + ": is a directory, not a file");
  // A sparse file past the 64 MiB cap is refused before it is read.
  const std::string big = temp_path("big.json");
  write(big, "{");
  REQUIRE(::truncate(big.c_str(), (off_t(64) << 20) + 1) == 0);
  CHECK(refusal(load_weights_file(big)) == big + ": larger than the limit of 67108864 bytes");
  ::unlink(big.c_str());

#ifdef DEIXIS_CLI
  const std::string session = temp_path("session.csv");
  write(session, "frame\n");
  const std::string out = temp_path("out.csv");
  const std::string before = "an earlier output that must survive\n";
  for (const std::string& content : {std::string("{\"about\": 1e400}"), with_first_value("1e309"),
                                     with_first_value("1e39")}) {
    write(temp_path("cli.json"), content);
    write(out, before);
    const std::string err = temp_path("cli.err");
    const std::string cmd = std::string(DEIXIS_CLI) + " retarget --weights " + temp_path("cli.json") + " --out " + out +
                            " " + session + " 2> " + err;
    const int status = std::system(cmd.c_str());
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 2);
    std::string text, message;
    REQUIRE(read_file(out, text));
    CHECK(text == before);
    REQUIRE(read_file(err, message));
    INFO(message);
    CHECK(message.find("deixis retarget: " + temp_path("cli.json") + ": ") == 0);
    CHECK(message.find("out of range") != std::string::npos);
  }
#endif
}
