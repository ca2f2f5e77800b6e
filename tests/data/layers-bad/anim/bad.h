// A deliberate violation for the layering check's own test: anim must not know gpu.
#pragma once
#include "holocast/gpu/vulkan_context.h"
#include "holocast/cgh/scene.h"
