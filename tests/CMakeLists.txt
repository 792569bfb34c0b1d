# populated by later work
