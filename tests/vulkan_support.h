// The tests' Vulkan helpers: a context with the validation layer on, and the check that it
// logged nothing.
#pragma once

#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "holocast/gpu/vulkan_context.h"
#include "tests/test_support.h"

namespace holocast::test {

// Every Vulkan test runs with the validation layer on; the context's messages are checked by
// the caller (EXPECT_NO_VALIDATION) before it is destroyed.
inline std::unique_ptr<gpu::VulkanContext> makeValidatedContext() {
  return std::make_unique<gpu::VulkanContext>("", true);
}

#define EXPECT_NO_VALIDATION(ctx)                                    \
  do {                                                               \
    auto messages__ = (ctx).validationMessages();                    \
    EXPECT_TRUE(messages__.empty())                                  \
        << messages__.size() << " validation message(s), first: "   \
        << (messages__.empty() ? std::string() : messages__[0]);     \
  } while (0)

}  // namespace holocast::test
