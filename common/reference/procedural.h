// A procedural surface for interior aliasing (book 10.2.3's warning about multisampling): a
// cosine grating, v(p) = 0.5 + 0.5 cos(k . p + phase), p in window pixels. Multisampling shades
// a fragment once per pixel (at its centre) unless sample shading asks for once per sample, so
// a surface whose shading varies faster than the pixel grid aliases INSIDE every polygon,
// however many coverage samples there are. The grating's box average over a pixel has a closed
// form, so the reference for it is exact, not estimated.
#pragma once

#include "image/image.h"

#include <glm/glm.hpp>
#include <span>

namespace aa::ref {

struct Grating {
    glm::dvec2 k{0.0}; // radians per pixel, in x and y
    double phase = 0.0;

    // Stripes of `period_px` pixels (one light and one dark band) whose bands run at
    // `angle_deg` from the y axis (k points at angle_deg from the x axis).
    static Grating stripes(double period_px, double angle_deg, double phase = 0.0);

    double value(glm::dvec2 p) const;
    // The exact mean of value() over pixel [i, i+1] x [j, j+1]: the cosine's mean over a unit
    // square is its value at the centre times sinc(kx / 2) sinc(ky / 2), sinc(a) = sin(a) / a.
    double pixel_average(int i, int j) const;
};

// The box-filtered image of the grating (grey, alpha 1): exact to double rounding.
Image render_grating(const Grating& g, int width, int height);

// What point sampling gives: each pixel the mean of value() at pixel + position over
// `positions` (pixel-relative), each value first rounded to 8 bits when `quantize8` (as RGBA8
// samples store it). With one position at (0.5, 0.5): shading once per pixel.
Image render_grating_sampled(const Grating& g, int width, int height,
                             std::span<const glm::dvec2> positions, bool quantize8);

} // namespace aa::ref
