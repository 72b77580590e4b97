#pragma once

#include "cdemo/core/reuse.hpp"

namespace cdemo::core {

// Beyond the paper (docs/algorithms.md, "Approvals as evidence"): each approval is the
// teacher saying "here the proposed choice is right", so it marks where a correction
// must not fire. The approval veto lets a correction the reuse rule chose fire only
// where it is closer to the current state than the closest approval of the same
// decision point that approved another choice; otherwise the hand-coded choice stands.
// `approvals` holds the approved states as corrections whose choice is the approved one
// (null or empty: the decision is returned as it is). Only a decision that replays a
// correction pays for the extra lookup.
[[nodiscard]] Decision apply_approval_veto(Decision decision, const ObservedState& state,
                                           const CorrectionLookup* approvals);

}  // namespace cdemo::core
