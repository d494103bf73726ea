#pragma once
// Short-range guiding, case (a) of thesis 5.2 (Fig 5.1): head-to-tail adhesion, forces on both
// cells (action and reaction). The law (laws/head_tail_adhesion.cpp) owns the shared guiding
// keys; the term is HeadTailGuiding (myxo/laws/guiding.hpp) with GuidingCase::Adhesion.
#include "myxo/laws/guiding.hpp"
