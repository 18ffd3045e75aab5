"""Opens every feature layer of a project file in QGIS (its Python API, headless) and prints, as
one JSON object, what QGIS makes of each: valid, its feature count and geometry type, whether its
default style came from the file's layer_styles, its renderer and its labels. Run by
test_qgis.py under /usr/bin/python3 (Debian's python3-qgis), in its own process."""

import json
import os
import sys

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from qgis.core import QgsApplication, QgsVectorLayer, QgsWkbTypes  # noqa: E402


def describe(path, name):
    layer = QgsVectorLayer(f"{path}|layername={name}", name, "ogr")
    out = {"valid": layer.isValid()}
    if not layer.isValid():
        return out
    message, loaded = layer.loadDefaultStyle()
    out.update(features=layer.featureCount(), geometry=QgsWkbTypes.displayString(layer.wkbType()),
               style_loaded=loaded, style_message=message, labels=layer.labelsEnabled())
    labeling = layer.labeling()
    out["label_field"] = labeling.settings().fieldName if labeling is not None and layer.labelsEnabled() else None
    renderer = layer.renderer()
    out["renderer"] = renderer.type()
    # The categories and symbols are kept in names while they are read: a temporary's symbol is
    # freed with it.
    if renderer.type() == "categorizedSymbol":
        out["by"] = renderer.classAttribute()
        categories = renderer.categories()
        symbols = [c.symbol() for c in categories]
        out["categories"] = {str(c.value()): s.color().name() for c, s in zip(categories, symbols)}
        out["symbol"] = int(symbols[0].type()) if symbols else None
    elif renderer.type() == "singleSymbol":
        symbol = renderer.symbol()
        out["symbol"] = int(symbol.type())
        out["colour"] = symbol.color().name()
    return out


def main():
    app = QgsApplication([], False)
    app.initQgis()
    path = sys.argv[1]
    layers = sys.argv[2:]
    result = {name: describe(path, name) for name in layers}
    app.exitQgis()
    print(json.dumps(result))


if __name__ == "__main__":
    main()
