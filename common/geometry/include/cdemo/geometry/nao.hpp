#pragma once

// The Nao v3's joint limits (Aldebaran documentation) that both the robot's behaviour
// and the simulator obey; one value, not three copies of it (issue 26).
namespace cdemo::geometry {

inline constexpr double kNaoHeadYawLimit = 2.0857;    // radians, both sides
inline constexpr double kNaoHeadPitchMin = -0.6720;   // radians, up
inline constexpr double kNaoHeadPitchMax = 0.5149;    // radians, down

}  // namespace cdemo::geometry
