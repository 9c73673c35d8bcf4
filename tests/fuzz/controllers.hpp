#pragma once
// Every generated controller under fuzz: the driver calls runtime::MpcStep on the problem
// directly (Descriptor::problem()), so it can also run a copy with starved caps.
#include "bluerov2_heavy/bluerov2_heavy.hpp"
#include "bluerov2_heavy_offset_free/bluerov2_heavy_offset_free.hpp"
#include "koch2017/koch2017.hpp"
#include "koch2017_float/koch2017_float.hpp"
#include "koch2017_lagged/koch2017_lagged.hpp"
#include "koch2017_offset_free/koch2017_offset_free.hpp"
#include "koch2017_offset_free_lagged/koch2017_offset_free_lagged.hpp"

namespace holdfast::fuzz {

// Each generated controller's Descriptor (Problem, Workspace, problem()) is all the driver needs.
namespace g = generated;
using Koch2017 = g::koch2017::Descriptor;
using Koch2017Float = g::koch2017_float::Descriptor;
using Koch2017Lagged = g::koch2017_lagged::Descriptor;
using Koch2017OffsetFree = g::koch2017_offset_free::Descriptor;
using Koch2017OffsetFreeLagged = g::koch2017_offset_free_lagged::Descriptor;
using Bluerov2Heavy = g::bluerov2_heavy::Descriptor;
using Bluerov2HeavyOffsetFree = g::bluerov2_heavy_offset_free::Descriptor;

}  // namespace holdfast::fuzz
