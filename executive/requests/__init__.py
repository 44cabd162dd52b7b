"""Where stop requests come from while a run is going: the keyboard, a TCP
socket and signals, all onto one thread-safe queue the tree drains."""
