#!/usr/bin/env bash
# Regenerates every figure of docs/ from the current code: runs the runs
# whose figures the docs show and copies their PNGs (and the SVGs written
# beside the line plots) into docs/figures/ under the names the docs use.
# See docs/figures/README.md.
#
#   docs/figures/regenerate.sh [OUT]   # from the repository root; runs into OUT (default out/figures)
#
# The runs take about 4 minutes on two cores (2 of them the DEM half of
# the `engine=both` pipe), plus the build of compare.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
out=${1:-out/figures}
fig=docs/figures
cargo build --release -p compare
compare=target/release/compare

run() { # run NAME ARGS...: compare run ARGS... --out $out/NAME
    local name=$1
    shift
    echo "== compare run $* ($name)"
    "$compare" run "$@" --out "$out/$name" >/dev/null
}

# put RUN/FILE DOCS_NAME: copies the PNG (and its SVG, if any) into docs/figures/.
put() {
    local src=$out/$1 dst=$fig/$2
    cp "$src" "$dst"
    if [ -f "${src%.png}.svg" ]; then
        cp "${src%.png}.svg" "${dst%.png}.svg"
    fi
}

# docs/validation.md
run binary-collision binary-collision
put binary-collision/sweep_beta.png validation_binary_collision_sweep_beta.png
put binary-collision/sweep_eps.png validation_binary_collision_sweep_eps.png
run wall-friction wall-friction
put wall-friction/sweep_low_mu_beta.png validation_wall_friction_sweep_low_mu_beta.png
put wall-friction/incline_roll_v.png validation_wall_friction_incline_roll_v.png
run free-fall free-fall
put free-fall/flight_y.png validation_free_fall_flight_y.png
run stack stack
put stack/column_top.png validation_stack_column_top.png
run chung-ooi chung-ooi
put chung-ooi/oblique_speed_beta.png validation_chung_ooi_oblique_speed_beta.png
put chung-ooi/spin_pair_beta.png validation_chung_ooi_spin_pair_beta.png

# docs/validation-fall-cooling.md
run short-fall short-fall
put short-fall/time_vy_com.png validation_short_fall_vy_com.png
put short-fall/time_lag.png validation_short_fall_lag.png
put short-fall/time_E_diss.png validation_short_fall_e_diss.png
put short-fall/time_slip.png validation_short_fall_slip.png
run short-fall-tc short-fall --set dem_t_c=1e-5
put short-fall-tc/time_E_diss.png validation_short_fall_tc_e_diss.png
run cooling cooling
put cooling/time_T_tr.png validation_cooling_t_tr.png
put cooling/time_T_rot.png validation_cooling_t_rot.png
run cooling-phi025 cooling --set phi=0.25 --set t_end=40
put cooling-phi025/collisions_T_tr.png validation_cooling_phi025_t_tr_collisions.png
run cooling-dense cooling --set phi=0.45 --set eps=1 --set mu=0 --set beta0=-1 \
    --set n=200 --set t_end=10 --set dem_t_c=1e-4
put cooling-dense/time_Z.png validation_cooling_dense_z.png

# docs/pipe-fall.md and docs/rough-walls.md (seed 1, the defaults otherwise)
run pipe-poly pipe-fall
put pipe-poly/fig1.png fig1_polydisperse.png
put pipe-poly/fig1.png rough_walls_fig1_flat_poly.png
put pipe-poly/packing.png packing_polydisperse.png
put pipe-poly/stress.png stress_polydisperse.png
put pipe-poly/hydrostatic.png hydrostatic_polydisperse.png
run pipe-mono pipe-fall --set w0=0
put pipe-mono/fig1.png fig1_monodisperse.png
put pipe-mono/fig1.png rough_walls_fig1_flat_mono.png
run pipe-mono-rows pipe-fall --set w0=0 --set slice=1.7320508
put pipe-mono-rows/packing.png packing_monodisperse.png
put pipe-mono-rows/stress.png stress_monodisperse.png
run pipe-rough-poly pipe-fall --set wall=rough --set wall_w0=0.2
put pipe-rough-poly/fig1.png rough_walls_fig1_rough_poly.png
run pipe-rough-mono pipe-fall --set wall=rough --set w0=0
put pipe-rough-mono/fig1.png rough_walls_fig1_rough_mono.png
run pipe-both pipe-fall --set engine=both
put pipe-both/fall_com_lag.png pipe_both_com_lag.png
put pipe-both/fall_activity.png pipe_both_activity.png
put pipe-both/fall_vy_wall.png pipe_both_vy_wall.png
put pipe-both/fall_e_diss.png pipe_both_e_diss.png
put pipe-both/dem/fig1.png fig1_polydisperse_dem.png

# docs/performance.md: the scaling figure, from its CSV of measured figures
cargo run -p ed --release --example scaling_plot -- "$fig/ed_scaling.csv" "$fig/ed_scaling.png"

echo "docs/figures/ regenerated from $out"
