"""`vbic-demo bench`: the physics step bench and the session bench with its headless client."""
