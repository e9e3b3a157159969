#include "storey/renderer/egl_context.hpp"

#include <gtest/gtest.h>

#include "renderer_test_util.hpp"

namespace storey::renderer {
namespace {

TEST(EglContext, CreatesAnOpenGl33ContextWithoutADisplay) {
  EglContext* c = testing::context();
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->platform() == "surfaceless" || c->platform() == "device") << c->platform();
  EXPECT_NE(c->description().find("OpenGL"), std::string::npos) << c->description();
}

TEST(EglContext, ForcedPlatformsGiveAContextOrAClearError) {
  testing::context();  // the shared context stays current after these are gone
  for (EglPlatform p : {EglPlatform::kSurfaceless, EglPlatform::kDevice}) {
    DiagnosticList d;
    std::unique_ptr<EglContext> c = EglContext::create({.platform = p}, d);
    if (c) {
      EXPECT_EQ(c->platform(), p == EglPlatform::kDevice ? "device" : "surfaceless");
    } else {
      EXPECT_TRUE(d.has_io_errors()) << d.to_string();
    }
  }
  EXPECT_TRUE(testing::context()->make_current());
}

TEST(EglContext, ParsesPlatformNames) {
  EglPlatform p = EglPlatform::kAuto;
  EXPECT_TRUE(parse_egl_platform("device", &p));
  EXPECT_EQ(p, EglPlatform::kDevice);
  EXPECT_TRUE(parse_egl_platform("surfaceless", &p));
  EXPECT_EQ(p, EglPlatform::kSurfaceless);
  EXPECT_TRUE(parse_egl_platform("auto", &p));
  EXPECT_EQ(p, EglPlatform::kAuto);
  EXPECT_FALSE(parse_egl_platform("x11", &p));
}

}  // namespace
}  // namespace storey::renderer
