"""What the run's side and the recording's process agree on: how often each kind of sample
is kept, and the message that opens a recording."""

SLOW_EVERY = 5  # recorded ticks per sample of the diagnostic signals (errors, waves, energies)
ANIMATE_EVERY = 10  # recorded ticks per frame of the 3D cell
OPEN = "open"  # the first message: the recording's file, the cell and its view
