"""dkff_localization: HD map server, simulator and evaluation tools (the generated messages are .msg / .srv)."""
