# Source me: `. ./env.sh` gives a shell with the venv, the built workspace and loopback-only DDS.
_wheelclimb_root=$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")" && pwd)
if [ ! -f "$_wheelclimb_root/install/setup.bash" ]; then
    echo "env.sh: workspace not built yet; run 'make setup' first" >&2
    return 1 2>/dev/null || exit 1
fi
export VIRTUAL_ENV="$_wheelclimb_root/.venv"
export PATH="$VIRTUAL_ENV/bin:$PATH"
export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export CMAKE_PREFIX_PATH="$VIRTUAL_ENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
# shellcheck disable=SC1091
. "$_wheelclimb_root/install/setup.bash"
# numba's compiled-kernel caches outside the source tree (it would write them beside the modules,
# into src/ when tests import from there): documented commands leave the tree as it was.
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/wheelclimb/numba}"
# No DDS traffic may leave this machine unless the user chose otherwise.
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
# The command-line tools, as `wheelclimb-sim`, `wheelclimb-diag`, `wheelclimb-campaign` and
# `wheelclimb-bag`.
export PATH="$_wheelclimb_root/install/wheelclimb_sim/lib/wheelclimb_sim:$_wheelclimb_root/install/wheelclimb_diag/lib/wheelclimb_diag:$_wheelclimb_root/install/wheelclimb_campaign/lib/wheelclimb_campaign:$_wheelclimb_root/install/wheelclimb_bag/lib/wheelclimb_bag:$PATH"
unset _wheelclimb_root
