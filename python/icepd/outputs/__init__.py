"""What a run writes besides its checkpoints: history.csv (`history.py`), ParaView frames
(`frames.py`, with the structures' surfaces of `surfaces.py`), the line load (`line_load.py`),
fragments (`fragments.py`) and the plots (`plots.py`)."""
