"""The object catalogue: what the world can hold, independent of any one world.

``shapes`` has the part and object types and ``spawn`` (one object as a pybullet body);
``machine_shop`` and ``benchmark`` build the two object sets that ``objects`` joins and looks up
by id; ``scene`` draws which objects go where on the workspace floor.
"""
