"""Constants of the drawn two-station route the schema tests share (a uniquely named module,
so importing it never picks up another folder's ``conftest``)."""

TAG_POSITIONS_M = {1: (0.05, 0.2), 2: (0.25, 0.2), 3: (0.43, 0.2), 9: (0.55, 0.2), 4: (0.5, 0.06)}
