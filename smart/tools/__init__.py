"""What the project's own tooling uses, apart from the core: scenes of ideal robots around a
beam (`scenes`: the tests', the README's example's and the bench's) and the bench's samples of
the network's and the cell's ticks (`bench`, behind `smart bench`)."""
