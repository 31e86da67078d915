# Sourced by the benches that fly one aircraft's mission and reserve at fixed 0.1 s steps,
# summaries only: the pipeline of `aircraft` under attitude `law`, one case per cruise speed in
# `speeds` (a comma-separated list, m/s), on stdout. Run from the project's root.
#   pipeline aircraft law speeds
pipeline() {
    cat <<EOF_PIPELINE
catalog = "$PWD/catalog"
aircraft = ["$1"]
attitude = "$2"
landing = "paper"
atmosphere = "paper_constant"
power_basis = "propulsive"
[mission]
dt_s = 0.1
[[sweep]]
aircraft = ["$1"]
[sweep.parameters]
"mission.cruise_speed_mps" = [$3]
EOF_PIPELINE
}
