#!/usr/bin/env bash
# Renders one whitted image as tiles, or the frames of a scene's camera path, as GNU parallel
# jobs: on this machine's cores, or on --sshlogin hosts. docs/render-farm.md is the user's guide.
#
#   scripts/farm-parallel.sh [OPTIONS] tiles --grid CxR -- [WHITTED ARGS] -o whole.png
#   scripts/farm-parallel.sh [OPTIONS] frames A..B      -- [WHITTED ARGS] -o out-%04d.png
#
# Every job runs with --skip-existing, so running the same command again redoes only the jobs
# whose output is missing or records another render; whitted writes each output atomically, so
# a job that was killed leaves nothing under its output's name.
set -euo pipefail

prog=farm-parallel

usage() {
    cat <<'EOF'
usage: farm-parallel.sh [OPTIONS] tiles --grid CxR [--tile-dir DIR] -- [WHITTED ARGS] -o whole.png
       farm-parallel.sh [OPTIONS] frames A..B -- [WHITTED ARGS] -o out-%04d.png

tiles   render the image as C×R crop windows, one job each, into DIR/tile-ROW-COL.png
        (DIR: the output's name without its extension, plus .tiles), then assemble them
frames  render frames A to B (both included) of the scene's camera path, one job each

options:
  --jobs J            jobs at once on each host (default: one per core)
  --sshlogin S        run jobs on this host too (GNU parallel's syntax, repeatable; ':' is this one)
  --sshloginfile F    read hosts from F (repeatable)
  --workdir DIR       on the hosts, run in DIR (GNU parallel's --workdir)
  --transferfile F    copy F (the scene, its meshes and textures) to each host before its job,
                      and bring each job's output back (repeatable; paths relative)
  --retries N         tries of a job in all, each on another host if there is one (GNU
                      parallel's --retries; default 2: a failed job is tried once more)
  -h, --help          this message

WHITTED=path selects the binary (default: whitted on PATH, else the repository's
target/release/whitted); remote hosts need it at that path too. Each job gets --threads 1
unless the whitted arguments give --threads.
EOF
}

# A bad argument: one line saying what, then the usage, exit 2 (as whitted does).
bad() {
    echo "$prog: $*" >&2
    usage >&2
    exit 2
}

# A failure that is not the arguments' fault: one line, exit 1.
fail() {
    echo "$prog: $*" >&2
    exit 1
}

mode=""
grid=""
range=""
tile_dir=""
retries=2
remote=0
transfer=0
parallel_opts=()

# The value of option $1, given as its next argument ($2, present when $# > 1).
value_of() {
    [[ $# -gt 1 ]] || bad "$1 needs a value"
    [[ -n $2 ]] || bad "$1 needs a value, got an empty one"
}

while [[ $# -gt 0 ]]; do
    case $1 in
    --)
        shift
        break
        ;;
    -h | --help)
        usage
        exit 0
        ;;
    --jobs | -j)
        value_of "$@"
        [[ $2 =~ ^[1-9][0-9]*$ ]] || bad "--jobs must be a whole number above 0, got '$2'"
        parallel_opts+=(--jobs "$2")
        shift 2
        ;;
    --sshlogin | -S | --sshloginfile | --slf)
        value_of "$@"
        parallel_opts+=("$1" "$2")
        remote=1
        shift 2
        ;;
    --workdir | --wd)
        value_of "$@"
        parallel_opts+=(--workdir "$2")
        shift 2
        ;;
    --transferfile | --tf)
        value_of "$@"
        [[ -e $2 ]] || bad "--transferfile '$2' does not exist"
        parallel_opts+=(--transferfile "$2")
        transfer=1
        shift 2
        ;;
    --retries)
        value_of "$@"
        [[ $2 =~ ^[1-9][0-9]*$ ]] || bad "--retries must be a whole number above 0, got '$2'"
        retries=$2
        shift 2
        ;;
    --grid)
        value_of "$@"
        grid=$2
        shift 2
        ;;
    --tile-dir)
        value_of "$@"
        tile_dir=$2
        shift 2
        ;;
    tiles | frames)
        [[ -z $mode ]] || bad "give one mode, got '$mode' and '$1'"
        mode=$1
        shift
        ;;
    -*)
        bad "unknown option '$1' (whitted's arguments go after --)"
        ;;
    *)
        [[ $mode == frames && -z $range ]] || bad "unexpected argument '$1'"
        range=$1
        shift
        ;;
    esac
done

[[ -n $mode ]] || bad "say tiles or frames"
[[ $# -gt 0 ]] || bad "no whitted arguments: give them after --, with -o"
if [[ $mode == tiles ]]; then
    [[ -n $grid ]] || bad "tiles needs --grid CxR"
    [[ -z $range ]] || bad "tiles takes no frame range"
else
    [[ -z $grid && -z $tile_dir ]] || bad "--grid and --tile-dir are for tiles"
    [[ -n $range ]] || bad "frames needs a range A..B"
fi
if [[ $transfer == 1 && $remote == 0 ]]; then
    bad "--transferfile is for --sshlogin hosts"
fi

# shellcheck source=scripts/farm-common.sh
source "$(dirname "${BASH_SOURCE[0]}")/farm-common.sh"
farm_split_args "$mode" "$@"
out=$farm_out
if [[ $mode == tiles ]]; then
    farm_parse_grid "$grid"
    cols=$farm_cols
    rows=$farm_rows
    [[ -n $tile_dir ]] || tile_dir=${out%.png}.tiles
else
    [[ $range =~ ^([0-9]+)\.\.([0-9]+)$ ]] ||
        bad "frames needs A..B (whole numbers, both included), got '$range'"
    first=$((10#${BASH_REMATCH[1]}))
    last=$((10#${BASH_REMATCH[2]}))
    [[ $first -le $last ]] || bad "frame range $range runs backwards"
    # One conversion, so that each frame has its own file.
    [[ $out =~ ^([^%]*)%(0[0-9]+)?d([^%]*)$ ]] ||
        bad "-o '$out' needs one frame number, %d or %0Nd (e.g. out-%04d.png)"
    out_before=${BASH_REMATCH[1]}
    out_width=${BASH_REMATCH[2]}
    out_after=${BASH_REMATCH[3]}
fi

parallel --version 2>/dev/null | grep -q '^GNU parallel' ||
    fail "GNU parallel is not installed (Debian: apt-get install parallel)"

farm_find_whitted

scratch=$(mktemp -d "${TMPDIR:-/tmp}/$prog.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
jobs_file=$scratch/jobs
joblog=$scratch/joblog
ended=$scratch/ended
errors=$scratch/errors

# Column 1 of each job line is the file the job writes; column 2 its crop window or frame.
outputs_list=()
if [[ $mode == tiles ]]; then
    mkdir -p "$tile_dir"
    for ((r = 0; r < rows; r++)); do
        for ((c = 0; c < cols; c++)); do
            tile=$(farm_tile_file "$tile_dir" "$r" "$c")
            outputs_list+=("$tile")
            printf '%s\t%s\n' "$tile" "$(farm_crop_window "$r" "$c" "$cols" "$rows")"
        done
    done >"$jobs_file"
    per_job=(--crop-window "{2}" -o "{1}")
else
    out_dir=$(dirname "$out")
    mkdir -p "$out_dir"
    for ((k = first; k <= last; k++)); do
        printf -v name "%s%${out_width}d%s" "$out_before" "$k" "$out_after"
        printf '%s\t%s\n' "$name" "$k"
    done >"$jobs_file"
    # The name is made here, not by whitted from the pattern, so that --return and the
    # messages name the very file.
    per_job=(--frame "{2}" -o "{1}")
fi

base=("$WHITTED" "${farm_wargs[@]}")
[[ $farm_threads_given == 1 ]] || base+=(--threads 1)
base+=(--skip-existing)
# parallel runs the command line through a shell and quotes what it puts in for {1} and {2}
# itself, so everything else is quoted here, and the two placeholders are left bare.
command_line=$(printf '%q ' "${base[@]}")
for arg in "${per_job[@]}"; do
    case $arg in
    "{1}" | "{2}") command_line+="$arg " ;;
    *) command_line+="$(printf '%q' "$arg") " ;;
    esac
done
if [[ $transfer == 1 ]]; then
    # Without a shared file system the output's directory exists only here; {1//} is its
    # dirname on the host, and --return brings the file back.
    command_line="mkdir -p {1//} && $command_line"
    parallel_opts+=(--return "{1}")
fi

# --halt soon,fail=1: a job that fails after its retries is not a passing fault of one host,
# so no new job starts; the running ones finish, and what they finish a rerun skips.
status=0
# The jobs' stderr (which is where whitted says it skipped an output) is copied to a file as it
# passes, to count the skips; stdout goes by untouched.
{
    parallel --colsep '\t' --retries "$retries" --halt soon,fail=1 --joblog "$joblog" \
        --tagstring "{1}" "${parallel_opts[@]}" "$command_line" :::: "$jobs_file" \
        2>&1 >&3 3>&- | tee "$errors" >&2 3>&-
} 3>&1 || status=$?

# joblog columns: Seq Host Starttime JobRuntime Send Receive Exitval Signal Command, a line per
# try; a job's last try is what counts. Seq is the job's line in the jobs file.
awk -F'\t' 'FNR == NR { name[FNR] = $1; next }
    FNR > 1 { last[$1] = ($7 == 0 && $8 == 0) ? "ok" : "exit " $7 ", signal " $8 }
    END { for (seq in last) print name[seq] "\t" last[seq] }' "$jobs_file" "$joblog" >"$ended"
total=$(wc -l <"$jobs_file")
ok=$(grep -c $'\tok$' "$ended" || true)
failed=$(($(wc -l <"$ended") - ok))
skipped=$(grep -c $'^[^\t]*\tskipped \'.*\': it exists and records this render$' "$errors" || true)
summary="$prog: $total jobs, $skipped skipped (already rendered), $((ok - skipped)) run"
[[ $failed -eq 0 ]] || summary+=", $failed failed"
[[ $((ok + failed)) -eq $total ]] || summary+=", $((total - ok - failed)) not started"
echo "$summary"
if [[ $status -ne 0 || $failed -ne 0 || $((ok + failed)) -ne $total ]]; then
    grep -v $'\tok$' "$ended" | sort | sed "s/^/$prog: failed: /; s/\t/ (/; s/\$/)/" >&2
    # whitted's exit status 2 is a bad argument or scene, which a rerun would meet again.
    if grep -q $'\texit 2, signal 0$' "$ended"; then
        fail "whitted refused a job's arguments or scene (its message is above); fix them, then rerun"
    fi
    fail "some jobs failed; run the same command again to redo only those"
fi

if [[ $mode == tiles ]]; then
    "$WHITTED" assemble -o "$out" "${outputs_list[@]}" ||
        fail "assembling $out failed"
    echo "$prog: assembled $out from $total tiles in $tile_dir"
else
    echo "$prog: frames $first..$last written to $out"
fi
