"""Input and output: JSON and TOML read with limits and outputs checked before any work (:mod:`.files`), CSV
points (:mod:`.csvfile`), a tracking target's path (:mod:`.paths`), the progress bar (:mod:`.progress`) and the
error of a missing optional package (:mod:`.packages`)."""
