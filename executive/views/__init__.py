"""How a run shows itself: the plain and live terminal views, tree snapshots
and pictures, the JSON run report and the HTML run page."""
