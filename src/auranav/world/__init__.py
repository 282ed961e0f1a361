"""Track maps, RFID tags, the route graph derived from the drawing, legs and built-in layouts."""
