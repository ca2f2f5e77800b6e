// Allowed: the ground includes itself.
#pragma once
#include "holocast/cgh/units.h"
