/*
 * palette.c - the colour of a segment id or label index, shared by view pages, PLY files
 * and their legends.
 */
#include "tseg_view.h"

#include <math.h>

void tseg_view_color(int32_t id, uint8_t *rgb)
{
    /* HSV with hue stepped by the golden angle, two saturation/value levels. */
    double h = fmod((double)id * 137.50776405, 360.0) / 60.0;
    double s = (id / 7) % 2 ? 0.55 : 0.85, v = (id / 3) % 2 ? 0.80 : 0.95;
    int sector = (int)h;
    double f = h - sector, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
    double r, g, b;
    switch (sector % 6) {
    case 0: r = v, g = t, b = p; break;
    case 1: r = q, g = v, b = p; break;
    case 2: r = p, g = v, b = t; break;
    case 3: r = p, g = q, b = v; break;
    case 4: r = t, g = p, b = v; break;
    default: r = v, g = p, b = q; break;
    }
    rgb[0] = (uint8_t)lround(255 * r);
    rgb[1] = (uint8_t)lround(255 * g);
    rgb[2] = (uint8_t)lround(255 * b);
}
