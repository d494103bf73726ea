#pragma once
// Every force law of Chapters 2 and 3 (one header each in myxo/laws/, registered by name in
// sim/forces/laws.def), the body axes and the drag: a convenience for tests and tools that
// build terms by hand. The Model builds its terms from the registry (force_law.hpp).
#include "myxo/anisotropic_drag.hpp"
#include "myxo/body_axes.hpp"
#include "myxo/force_law.hpp"
#include "myxo/laws/angular_spring.hpp"
#include "myxo/laws/bending_limiter.hpp"
#include "myxo/laws/engines.hpp"
#include "myxo/laws/lateral_restriction.hpp"
#include "myxo/laws/linear_spring.hpp"
#include "myxo/laws/segment_contact.hpp"
