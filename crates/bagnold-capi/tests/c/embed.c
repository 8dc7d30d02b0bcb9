/* A C user's program: the seed cell from a profile's text, stepped, its columns read in
   place, σn changed midway, the summary as JSON, and two bad inputs reported by name. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bagnold.h"

static const char *PROFILE =
    "[particles]\nd_m = 0.04\n"
    "[drive]\nsigma_n_pa = 950.0\nshear_velocity_m_per_s = 3.0\n";

int main(void) {
    BagnoldCell *cell = NULL;
    if (bagnold_cell_from_profile_str(PROFILE, &cell) != BAGNOLD_OK) {
        printf("create failed: %s\n", bagnold_last_error());
        return 1;
    }
    if (bagnold_cell_step(cell, 100) != BAGNOLD_OK) {
        printf("step failed: %s\n", bagnold_last_error());
        return 1;
    }
    const double *x = NULL, *vx = NULL;
    size_t n = 0, nv = 0;
    bagnold_cell_column(cell, BAGNOLD_COLUMN_POS_X, &x, &n);
    bagnold_cell_column(cell, BAGNOLD_COLUMN_VEL_X, &vx, &nv);
    double vmin = 0.0;
    int finite = 1;
    for (size_t i = 0; i < n; i++) {
        finite &= isfinite(x[i]) && isfinite(vx[i]);
        if (vx[i] < vmin) vmin = vx[i];
    }
    printf("particles %zu %zu finite %d\n", n, nv, finite);
    /* The bottom platform moves at -V = -3 m/s. */
    printf("min vx %.3f\n", vmin);

    if (bagnold_cell_set_sigma_n(cell, 1900.0) != BAGNOLD_OK) return 1;
    if (bagnold_cell_step(cell, 50) != BAGNOLD_OK) return 1;
    char *json = NULL;
    if (bagnold_cell_summary_json(cell, &json) != BAGNOLD_OK) {
        printf("summary failed: %s\n", bagnold_last_error());
        return 1;
    }
    printf("summary %s\n", json);
    bagnold_string_free(json);

    int code = bagnold_cell_set_sigma_n(cell, -1.0);
    printf("bad sigma %d %s\n", code, bagnold_last_error());
    bagnold_cell_destroy(cell);

    BagnoldCell *bad = NULL;
    code = bagnold_cell_from_profile_str("[drive]\nsigma_n_pa = 1.0\nspeed = 2.0\n", &bad);
    printf("bad profile %d null %d %s\n", code, bad == NULL, bagnold_last_error());
    code = bagnold_cell_step(NULL, 1);
    printf("null cell %d\n", code);
    return 0;
}
