#!/usr/bin/env bash
# Builds the demo video from the packaged real photo (python-matplotlib-data):
# 10 s, 640x360, 25 fps, H.264. The face pans, zooms and rolls (about +-7 degrees) but keeps
# its expression, so any change in measured asymmetry is measurement noise.
# usage: make_demo_video.sh OUT.mp4 [IMAGE] [SECONDS]   (SECONDS default 10; the motion repeats every 10 s)
set -euo pipefail
out=${1:?usage: make_demo_video.sh OUT.mp4 [IMAGE] [SECONDS]}
image=${2:-/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg}
[ -n "$image" ] || image=/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg
seconds=${3:-10}
case $seconds in ''|*[!0-9]*) echo "make_demo_video: SECONDS must be a whole number, got '$seconds'" >&2; exit 2 ;; esac
[ -r "$image" ] || { echo "make_demo_video: cannot read '$image' (install python-matplotlib-data)" >&2; exit 3; }
mkdir -p "$(dirname "$out")"
# The 512x600 photo sits on a 1280x720 grey canvas with its face near (657, 300); zoompan
# cuts a moving 16:9 window around the face and scales it to 640x360.
ffmpeg -y -loglevel error -loop 1 -framerate 25 -i "$image" -filter_complex \
  "[0:v]pad=1280:720:384:60:color=0x808080,rotate=a='0.12*sin(2*PI*t/5)':fillcolor=0x808080,zoompan=z='2.0+0.35*sin(2*PI*on/250)':x='657-iw/zoom/2+50*sin(2*PI*on/125)':y='300-ih/zoom/2+15*cos(2*PI*on/100)':d=1:s=640x360:fps=25,format=yuv420p" \
  -frames:v $((seconds * 25)) -c:v libx264 -preset veryfast -crf 18 "$out.part.mp4"
mv "$out.part.mp4" "$out"
