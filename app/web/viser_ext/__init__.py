"""viser past its public API, behind one wall: the contract, the fast publishing path, the input gate, the player."""
