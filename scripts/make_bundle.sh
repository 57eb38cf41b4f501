#!/usr/bin/env bash
# Packs a built mmsim with every shared library it needs that a bare node may lack (all but
# glibc's own and the GPU driver's) into one tar.gz: how a farm deploys mmsim on nodes without
# dev packages. The CUDA runtime is linked statically, so a node needs only the NVIDIA driver.
#   scripts/make_bundle.sh [BUILD_DIR] [OUTPUT.tar.gz]
# On the node: tar xzf mmsim-bundle.tar.gz && mmsim-bundle/mmsim run scene.json
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-dist/mmsim-bundle.tar.gz}
binary="$build/mmsim"
[ -x "$binary" ] || { echo "make_bundle: $binary not built (run scripts/build.sh)" >&2; exit 66; }
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
root="$stage/mmsim-bundle"
mkdir -p "$root/lib" "$root/bin"
cp "$binary" "$root/bin/mmsim"
# glibc and the dynamic loader come from the node (they must match its kernel); libcuda is
# the driver's. Everything else travels.
skip='^(linux-vdso|ld-linux|libc\.so|libm\.so|libdl\.so|libpthread\.so|librt\.so|libutil\.so|libresolv\.so|libcuda\.so)'
ldd "$binary" | awk '/=> \//{print $1" "$3}' | while read -r name path; do
  if ! [[ $name =~ $skip ]]; then cp -L "$path" "$root/lib/$name"; fi
done
cat >"$root/mmsim" <<'WRAP'
#!/bin/sh
# Runs the bundled mmsim with its own libraries.
here=$(cd "$(dirname "$0")" && pwd)
LD_LIBRARY_PATH="$here/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" exec "$here/bin/mmsim" "$@"
WRAP
chmod +x "$root/mmsim"
cp -r configs "$root/configs"
mkdir -p "$(dirname "$out")"
tar -C "$stage" -czf "$out" mmsim-bundle
echo "bundle: $out ($(du -h "$out" | cut -f1), $(ls "$root/lib" | wc -l) libraries)"
