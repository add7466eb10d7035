"""Every use of viser's private names: the frame channel and the pose wire, behind one wall."""
