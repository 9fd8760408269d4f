"""Dear PyGui builders of the editor's panels. Builders read :class:`~editor.state.AppState`;
their callbacks are one line calling an :mod:`editor.actions` function; ``sync`` functions
put the state's values back into the widgets (widgets are never the truth)."""
