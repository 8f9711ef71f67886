#pragma once
// bot_core.image_t's generated header, included through here: for a type that holds another LCM type, lcm-gen's
// C++ compares a function pointer with void* in the recursive fingerprint, which -Wpedantic rejects; the code is
// LCM's and correct on every platform LCM runs on.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include <bot_core/image_t.hpp>
#pragma GCC diagnostic pop
