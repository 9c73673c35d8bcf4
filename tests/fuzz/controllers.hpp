#pragma once
// Every generated controller under fuzz, box-only and constrained: the driver calls runtime::MpcStep
// on the problem directly (Descriptor::problem()), so it can also run a copy with starved caps.
#include "bluerov2_heavy/bluerov2_heavy.hpp"
#include "bluerov2_heavy_arm_envelope/bluerov2_heavy_arm_envelope.hpp"
#include "bluerov2_heavy_long/bluerov2_heavy_long.hpp"
#include "bluerov2_heavy_offset_free/bluerov2_heavy_offset_free.hpp"
#include "koch2017/koch2017.hpp"
#include "koch2017_depth_ceiling/koch2017_depth_ceiling.hpp"
#include "koch2017_float/koch2017_float.hpp"
#include "koch2017_lagged/koch2017_lagged.hpp"
#include "koch2017_offset_free/koch2017_offset_free.hpp"
#include "koch2017_offset_free_lagged/koch2017_offset_free_lagged.hpp"
#include "koch2017_pitch_envelope/koch2017_pitch_envelope.hpp"
#include "koch2017_pitch_envelope_float/koch2017_pitch_envelope_float.hpp"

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
using Bluerov2HeavyLong = g::bluerov2_heavy_long::Descriptor;  // 80 steps in 10 move blocks
// Constrained controllers (kNumRows > 0: rows on predicted states and inputs).
using Koch2017PitchEnvelope = g::koch2017_pitch_envelope::Descriptor;            // soft rows
using Koch2017DepthCeiling = g::koch2017_depth_ceiling::Descriptor;              // hard rows
using Bluerov2HeavyArmEnvelope = g::bluerov2_heavy_arm_envelope::Descriptor;     // soft and hard rows, 8 inputs
using Koch2017PitchEnvelopeFloat = g::koch2017_pitch_envelope_float::Descriptor;  // soft rows, float

}  // namespace holdfast::fuzz
