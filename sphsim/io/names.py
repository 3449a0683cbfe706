"""What the files of a run folder are called: snapshot_NNNN.h5 (sphsim.io.snapshot.snapshot_path),
diagnostics.csv (sphsim.run.diagnostics), restart.h5, final.png, movie.gif / movie.mp4 and a
collision's relaxed stars. The run folder (sphsim.run.output), the collision scene, the movies
and the CLI all take the names from here.
"""
SNAPSHOT_GLOB = "snapshot_*.h5"
RESTART_FILE = "restart.h5"
FINAL_FIGURE = "final.png"
MOVIE_FILES = ("movie.gif", "movie.mp4")
RELAXED_FILES = ("relaxed_star1.h5", "relaxed_star2.h5")
