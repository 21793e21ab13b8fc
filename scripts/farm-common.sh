# shellcheck shell=bash
# The farm_* variables set here are read by the sourcing script.
# shellcheck disable=SC2034
# What scripts/farm-parallel.sh and scripts/slurm-tiles.sh share: reading whitted's arguments,
# the tile grid, and finding the binary, so that both runners make the same jobs. Sourced; the
# sourcing script defines `bad` (a bad argument: message, exit 2) and `fail` (exit 1).

# Splits whitted's arguments "$2"... for mode $1 (tiles or frames) into `farm_out` (the -o file,
# or the frames' pattern), `farm_wargs` (the rest, less what the runner sets per job) and
# `farm_threads_given` (1 if they give --threads).
farm_split_args() {
    local mode=$1
    shift
    farm_out=""
    farm_threads_given=0
    farm_wargs=()
    while [[ $# -gt 0 ]]; do
        case $1 in
        -o | --output)
            [[ $# -gt 1 ]] || bad "$1 needs a file name"
            farm_set_out "$2"
            shift 2
            continue
            ;;
        --output=*) farm_set_out "${1#--output=}" ;;
        -o?*) farm_set_out "${1#-o}" ;;
        --threads | --threads=*)
            farm_threads_given=1
            farm_wargs+=("$1")
            ;;
        --skip-existing) ;; # every job gets it
        --region | --region=* | --crop-window | --crop-window=*)
            [[ $mode == frames ]] || bad "$1: tiles sets each job's crop window itself"
            farm_wargs+=("$1")
            ;;
        --frame | --frame=*)
            [[ $mode == tiles ]] || bad "$1: frames sets each job's frame itself (give the range A..B)"
            farm_wargs+=("$1")
            ;;
        --frames | --frames=*)
            bad "$1: give the range as 'frames A..B' to the runner, not to whitted"
            ;;
        --stats-json | --stats-json=* | --sample-map | --sample-map=*)
            bad "$1: every job would write that one file; leave it out"
            ;;
        assemble)
            bad "'assemble' is not a render; the runner runs it"
            ;;
        *) farm_wargs+=("$1") ;;
        esac
        shift
    done
    [[ -n $farm_out ]] || bad "whitted arguments need -o FILE (the image, or the frames' pattern)"
    [[ $farm_out != - ]] || bad "-o - cannot be tiled or framed; name a file"
    if [[ $mode == tiles ]]; then
        [[ $farm_out == *.png ]] || bad "tiles are assembled into a PNG: -o must end in .png, got '$farm_out'"
    fi
}

farm_set_out() {
    [[ -z $farm_out ]] || bad "whitted arguments name two outputs, '$farm_out' and '$1'"
    [[ -n $1 ]] || bad "-o needs a file name"
    farm_out=$1
}

# Reads a grid CxR into `farm_cols` and `farm_rows`.
farm_parse_grid() {
    [[ $1 =~ ^([1-9][0-9]*)[xX]([1-9][0-9]*)$ ]] ||
        bad "--grid must be CxR (columns x rows, each above 0), got '$1'"
    farm_cols=${BASH_REMATCH[1]}
    farm_rows=${BASH_REMATCH[2]}
}

# The crop window of the tile in row $1, column $2 of a grid of $3 columns and $4 rows: whitted
# rounds each fraction's pixel bound up, so neighbouring windows share their edge exactly.
farm_crop_window() {
    local r=$1 c=$2 cols=$3 rows=$4
    echo "$c/$cols,$((c + 1))/$cols,$r/$rows,$((r + 1))/$rows"
}

# The file a tile is written to, in tile directory $1.
farm_tile_file() {
    echo "$1/tile-$2-$3.png"
}

# Sets WHITTED, unless the user did: whitted on PATH, else the repository's release build.
farm_find_whitted() {
    local repo
    repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
    if [[ -z ${WHITTED:-} ]]; then
        if command -v whitted >/dev/null; then
            WHITTED=whitted
        elif [[ -x $repo/target/release/whitted ]]; then
            WHITTED=$repo/target/release/whitted
        else
            fail "no whitted binary: none on PATH and no $repo/target/release/whitted (cargo build --release, or set WHITTED=path)"
        fi
    fi
    command -v "$WHITTED" >/dev/null || fail "WHITTED=$WHITTED is not an executable"
}
