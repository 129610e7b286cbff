"""What a movie can be asked for: frames of reference, background flows, frame count and speed.

Plain constants (no matplotlib), so that the command line shows them in its help without loading
the drawing code; the movie's data (:mod:`hydrotheory.analysis.movie_frames`) and its drawing
(:mod:`hydrotheory.figures.movie`) both use them.
"""

#: Frames of reference a movie can be drawn in.
FRAMES = ("lab", "evader", "pursuer")
#: Whose flow is the background: ``"auto"`` is the frame's own swimmer (the evader in the lab frame).
FIELDS = ("auto", "evader", "pursuer", "none")
#: Frames per movie unless asked otherwise: rows are subsampled evenly down to this many.
MAX_FRAMES = 200
FPS = 20
