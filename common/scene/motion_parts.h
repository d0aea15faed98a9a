// A scene split for motion blur's static-scene optimisations (book 10.7.1): the part that does
// not move, the part that does, and the forms the optimisations draw them in. GL-free: the GL
// side (samples/motion_blur/technique.h) draws these and the reference emulates the very same
// scenes.
#pragma once

#include "scene/scene.h"

namespace aa {

// The primitives that move (moving = true) or do not, in their order; everything else kept.
inline Scene motion_part(const Scene& scene, bool moving) {
    Scene part = scene;
    part.primitives.clear();
    for (const Primitive& p : scene.primitives)
        if (p.moves() == moving) part.primitives.push_back(p);
    return part;
}

// The moving part "drawn against a black background" (the book's step 2 of `accum`):
// background and the primitives' alpha 0, so that only the static pass (step 1) gives the
// frame its alpha.
inline Scene moving_on_black(const Scene& scene) {
    Scene moving = motion_part(scene, true);
    moving.background = {0, 0, 0, 0};
    for (Primitive& p : moving.primitives)
        p.color.a = 0;
    return moving;
}

// What `restore` shows: the static primitives first (saved once), then the moving ones. Under
// the depth test this is the scene itself (up to ties); in painter's order it differs where a
// moving primitive was drawn under a static one.
inline Scene static_first(const Scene& scene) {
    Scene s = motion_part(scene, false);
    for (const Primitive& p : motion_part(scene, true).primitives)
        s.primitives.push_back(p);
    return s;
}

} // namespace aa
