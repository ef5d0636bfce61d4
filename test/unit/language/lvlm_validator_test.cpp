// LvlmValidator: the image as a base64 data URL in an image_url part, strict reply checks,
// bad images and boxes, against a scripted server on 127.0.0.1.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "divnav/language/lvlm_validator.hpp"
#include "scripted_server.hpp"

namespace divnav {
namespace {

using nlohmann::json;
using test::ScriptedServer;

const std::string kDataDir = std::string(DIVNAV_SOURCE_DIR) + "/deploy/language";

std::vector<unsigned char> base64Decode(const std::string& in) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<unsigned char> out;
  int bits = 0;
  int acc = 0;
  for (char c : in) {
    const int v = value(c);
    if (v < 0) continue;
    acc = (acc << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

struct Frame {
  std::vector<std::uint8_t> rgb;
  ValidationRequest request;
};

/// A red frame (R=200, G=30, B=20) with a box in the middle.
Frame makeFrame(int width, int height) {
  Frame f;
  f.rgb.resize(static_cast<std::size_t>(width) * height * 3);
  for (std::size_t i = 0; i < f.rgb.size(); i += 3) {
    f.rgb[i] = 200;
    f.rgb[i + 1] = 30;
    f.rgb[i + 2] = 20;
  }
  f.request.image.rgb = {f.rgb.data(), width, height};
  f.request.box = {width / 4, height / 4, width / 2, height / 2};
  f.request.instruction = "find the remote on the table";
  f.request.decomposition.primary = "remote";
  f.request.decomposition.query_set = {"remote", "table"};
  return f;
}

std::unique_ptr<LvlmValidator> makeValidator(const ScriptedServer& server,
                                             LvlmValidatorConfig config = {}) {
  LvlmConfig c;
  c.base_url = server.baseUrl();
  c.model = "vision-model";
  c.max_attempts = 1;
  auto prompts = PromptSet::load(kDataDir, "validate");
  EXPECT_TRUE(prompts.hasValue()) << prompts.status().toString();
  return std::make_unique<LvlmValidator>(std::make_unique<LvlmClient>(c), std::move(*prompts),
                                         config);
}

TEST(Base64, KnownVectors) {
  auto enc = [](const std::string& s) {
    return base64Encode(reinterpret_cast<const unsigned char*>(s.data()), s.size());
  };
  EXPECT_EQ(enc(""), "");
  EXPECT_EQ(enc("f"), "Zg==");
  EXPECT_EQ(enc("fo"), "Zm8=");
  EXPECT_EQ(enc("foo"), "Zm9v");
  EXPECT_EQ(enc("foobar"), "Zm9vYmFy");
  const unsigned char bytes[] = {0xFB, 0xFF, 0x00};
  EXPECT_EQ(base64Encode(bytes, 3), "+/8A");
}

TEST(LvlmValidator, SendsTheImageAsADataUrlAndParsesTheAnswer) {
  ScriptedServer server;
  server.pushContent(
      R"({"primary_present": true, "constraint_holds": false, "reason": "the remote is on the sofa"})");
  auto validator = makeValidator(server);
  Frame frame = makeFrame(64, 48);
  auto result = validator->validate(frame.request);
  ASSERT_TRUE(result.hasValue()) << result.status().toString();
  EXPECT_TRUE(result->primary_present);
  EXPECT_FALSE(result->constraint_holds);
  EXPECT_FALSE(result->confirmed());
  EXPECT_EQ(result->reason, "the remote is on the sofa");

  const json body = json::parse(server.requests().at(0).body);
  const json& parts = body["messages"][1]["content"];
  ASSERT_TRUE(parts.is_array());
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0]["type"], "text");
  const std::string text = parts[0]["text"];
  EXPECT_NE(text.find("\"find the remote on the table\""), std::string::npos);
  EXPECT_NE(text.find("\"x_min\":16"), std::string::npos) << text;
  EXPECT_EQ(parts[1]["type"], "image_url");
  const std::string url = parts[1]["image_url"]["url"];
  const std::string prefix = "data:image/jpeg;base64,";
  ASSERT_EQ(url.rfind(prefix, 0), 0u);
  // The payload decodes to a 64x48 JPEG whose colour is still red (RGB order was respected).
  const auto bytes = base64Decode(url.substr(prefix.size()));
  const cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_COLOR);  // BGR
  ASSERT_FALSE(decoded.empty());
  EXPECT_EQ(decoded.cols, 64);
  EXPECT_EQ(decoded.rows, 48);
  const cv::Vec3b px = decoded.at<cv::Vec3b>(24, 32);
  EXPECT_NEAR(px[2], 200, 12);
  EXPECT_NEAR(px[1], 30, 12);
  EXPECT_NEAR(px[0], 20, 12);
  EXPECT_EQ(body["response_format"]["json_schema"]["name"], "validate");
}

// Issue 10, defect 1: the prompt carries the constraints the instruction states, never an
// inferred place (the rules infer "in the kitchen" for a lone cup; a cup elsewhere is a cup).
TEST(LvlmValidator, ThePromptStatesOnlyTheInstructionsConstraints) {
  ScriptedServer server;
  for (int i = 0; i < 3; ++i) {
    server.pushContent(R"({"primary_present": true, "constraint_holds": true, "reason": "ok"})");
  }
  auto validator = makeValidator(server);
  Frame frame = makeFrame(64, 48);
  Decomposition& d = frame.request.decomposition;
  d.instruction = "find the cup";
  d.primary = "cup";
  DecomposedTarget cup;
  cup.text = "cup";
  cup.is_primary = true;
  DecomposedTarget kitchen;
  kitchen.text = "kitchen";
  kitchen.kind = TargetKind::kInferred;
  kitchen.relation = "in";
  d.targets = {cup, kitchen};
  d.query_set = {"cup", "kitchen"};
  frame.request.instruction = "find the cup";
  ASSERT_TRUE(validator->validate(frame.request).hasValue());
  auto textOf = [&](std::size_t i) {
    const json body = json::parse(server.requests().at(i).body);
    return body["messages"][1]["content"][0]["text"].get<std::string>();
  };
  const std::string lone = textOf(0);
  EXPECT_NE(lone.find("\"stated_constraints\": []"), std::string::npos) << lone;
  EXPECT_EQ(lone.find("kitchen"), std::string::npos) << lone;
  // The same cup asked for "in the kitchen": now the instruction states it.
  d.targets[1].kind = TargetKind::kExplicit;
  frame.request.instruction = "find the cup in the kitchen";
  ASSERT_TRUE(validator->validate(frame.request).hasValue());
  const std::string stated = textOf(1);
  EXPECT_NE(stated.find(R"("stated_constraints": [{"objects":["kitchen"],"relation":"in"}])"),
            std::string::npos)
      << stated;
  // Typed relations (issue 17) go to the model with their kind and stated distance.
  d.targets[1].relation = "not in";
  RelationConstraint not_in;
  not_in.kind = RelationKind::kNegativeContainment;
  not_in.relation = "not in";
  not_in.related = {"kitchen"};
  RelationConstraint far;
  far.kind = RelationKind::kFarFrom;
  far.relation = "far from";
  far.related = {"sink"};
  far.radius_m = 3.0f;
  d.relations = {not_in, far};
  frame.request.instruction = "find the cup not in the kitchen, at least 3 m from the sink";
  ASSERT_TRUE(validator->validate(frame.request).hasValue());
  const std::string typed = textOf(2);
  EXPECT_NE(
      typed.find(R"({"kind":"negative_containment","objects":["kitchen"],"relation":"not in"})"),
      std::string::npos)
      << typed;
  EXPECT_NE(typed.find(
                R"({"distance_m":3.0,"kind":"far_from","objects":["sink"],"relation":"far from"})"),
            std::string::npos)
      << typed;
}

TEST(LvlmValidator, LargeFramesAreScaledWithTheirBox) {
  ScriptedServer server;
  server.pushContent(R"({"primary_present": true, "constraint_holds": true, "reason": "ok"})");
  LvlmValidatorConfig config;
  config.max_image_side_px = 100;
  config.use_png = true;
  auto validator = makeValidator(server, config);
  Frame frame = makeFrame(400, 200);
  auto result = validator->validate(frame.request);
  ASSERT_TRUE(result.hasValue()) << result.status().toString();
  EXPECT_TRUE(result->confirmed());
  const json body = json::parse(server.requests().at(0).body);
  const std::string url = body["messages"][1]["content"][1]["image_url"]["url"];
  ASSERT_EQ(url.rfind("data:image/png;base64,", 0), 0u);
  const cv::Mat decoded = cv::imdecode(
      base64Decode(url.substr(std::string("data:image/png;base64,").size())), cv::IMREAD_COLOR);
  EXPECT_EQ(decoded.cols, 100);
  EXPECT_EQ(decoded.rows, 50);
  const std::string text = body["messages"][1]["content"][0]["text"];
  EXPECT_NE(text.find("\"x_max\":50"), std::string::npos) << text;  // 200 px * 0.25
}

TEST(LvlmValidator, BadImagesAndBoxesAreRefusedWithoutARequest) {
  ScriptedServer server;
  auto validator = makeValidator(server);
  Frame frame = makeFrame(32, 32);
  ValidationRequest no_image = frame.request;
  no_image.image.rgb.rgb = nullptr;
  EXPECT_EQ(validator->validate(no_image).status().code(), ErrorCode::kInvalidArgument);
  ValidationRequest zero = frame.request;
  zero.image.rgb.width_px = 0;
  EXPECT_EQ(validator->validate(zero).status().code(), ErrorCode::kInvalidArgument);
  ValidationRequest outside = frame.request;
  outside.box = {10, 10, 40, 20};
  EXPECT_EQ(validator->validate(outside).status().code(), ErrorCode::kInvalidArgument);
  ValidationRequest empty_box = frame.request;
  empty_box.box = {10, 10, 10, 20};
  EXPECT_EQ(validator->validate(empty_box).status().code(), ErrorCode::kInvalidArgument);
  ValidationRequest bad_text = frame.request;
  bad_text.instruction = "\xff";
  EXPECT_EQ(validator->validate(bad_text).status().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(server.requestCount(), 0u);
}

TEST(LvlmValidator, ServerErrorsAreErrors) {
  ScriptedServer server;
  server.push({500, "{\"error\": \"image input is not supported\"}", 0, 0, ""});
  auto validator = makeValidator(server);
  Frame frame = makeFrame(16, 16);
  auto result = validator->validate(frame.request);
  ASSERT_FALSE(result.hasValue());
  EXPECT_NE(result.status().message().find("image input is not supported"), std::string::npos);
}

TEST(ValidationReply, StrictParsing) {
  EXPECT_TRUE(parseValidationReply(
                  R"({"primary_present": false, "constraint_holds": false, "reason": ""})", 300)
                  .hasValue());
  const std::vector<std::string> bad = {
      "",
      "yes",
      "[true, true]",
      R"({"primary_present": true, "constraint_holds": true})",
      R"({"primary_present": "yes", "constraint_holds": true, "reason": "r"})",
      R"({"primary_present": true, "constraint_holds": 1, "reason": "r"})",
      R"({"primary_present": true, "constraint_holds": true, "reason": 5})",
      R"({"primary_present": true, "constraint_holds": true, "reason": "r", "action": "open"})",
      R"({"primary_present": true, "constraint_holds": true, "reason": ")" + std::string(301, 'x') +
          "\"}",
  };
  for (const std::string& b : bad) {
    auto r = parseValidationReply(b, 300);
    EXPECT_FALSE(r.hasValue()) << b;
    EXPECT_EQ(r.status().code(), ErrorCode::kParse) << b;
  }
}

}  // namespace
}  // namespace divnav
