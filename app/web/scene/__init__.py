"""The 3D scene: the arm's nodes and meshes, the sphere, the object, contact drawings and the camera."""
