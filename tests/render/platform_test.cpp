// Both platforms start a GL 4.5 core context on llvmpipe; one that cannot start says
// which and why (PlatformError, a std::runtime_error).
#include <gtest/gtest.h>

#include <string>

#include "frameplan/render/platform.h"
#include "gl_functions.h"

namespace frameplan::render {
namespace {

class EachPlatform : public ::testing::TestWithParam<PlatformKind> {};

TEST_P(EachPlatform, StartsGl45CoreOnLlvmpipe) {
  std::unique_ptr<Platform> p = create_platform(GetParam());
  EXPECT_EQ(p->kind(), GetParam());
  EXPECT_NE(p->renderer().find("llvmpipe"), std::string::npos) << p->renderer();
  EXPECT_GE(p->gl_major() * 10 + p->gl_minor(), 45) << p->version();
  EXPECT_NE(p->version().find("Core Profile"), std::string::npos) << p->version();
  // The table is loaded through the platform and works.
  GLint max_samples = 0;
  p->gl().GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_samples);
  EXPECT_GE(max_samples, 4096);
  EXPECT_EQ(p->gl().GetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST_P(EachPlatform, UnavailableVersionIsAClearErrorNotACrash) {
  PlatformOptions options;
  options.kind = GetParam();
  options.gl_major = 9;
  options.gl_minor = 9;
  try {
    create_platform(options);
    FAIL() << "a GL 9.9 context should not start";
  } catch (const PlatformError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(std::string(platform_name(GetParam()))), std::string::npos) << what;
    EXPECT_NE(what.find("9.9"), std::string::npos) << what;
    EXPECT_EQ(e.kind(), GetParam());
  }
  // And the platform still starts afterwards.
  EXPECT_NO_THROW(create_platform(GetParam()));
}

TEST_P(EachPlatform, TwoAtOnceAndInTurn) {
  std::unique_ptr<Platform> a = create_platform(GetParam());
  std::unique_ptr<Platform> b = create_platform(GetParam());
  a->make_current();
  EXPECT_EQ(a->gl().GetError(), static_cast<GLenum>(GL_NO_ERROR));
  b.reset();
  a->make_current();
  EXPECT_NE(a->gl().GetString(GL_RENDERER), nullptr);
}

INSTANTIATE_TEST_SUITE_P(Platforms, EachPlatform,
                         ::testing::Values(PlatformKind::kOsmesa, PlatformKind::kEgl),
                         [](const ::testing::TestParamInfo<PlatformKind>& info) {
                           return std::string(platform_name(info.param));
                         });

TEST(Platform, ParsesNames) {
  EXPECT_EQ(parse_platform("osmesa"), PlatformKind::kOsmesa);
  EXPECT_EQ(parse_platform("egl"), PlatformKind::kEgl);
  EXPECT_FALSE(parse_platform("glx").has_value());
  EXPECT_EQ(platform_name(PlatformKind::kEgl), "egl");
}

TEST(Platform, PlatformErrorIsARuntimeError) {
  const PlatformError e(PlatformKind::kEgl, "no display");
  const std::runtime_error& base = e;
  EXPECT_STREQ(base.what(), "platform egl cannot start: no display");
}

}  // namespace
}  // namespace frameplan::render
