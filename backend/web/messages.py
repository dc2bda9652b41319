"""The message catalogue of the scripts: one dict per language, embedded in every page.

The keys are what frontend/src/i18n.js looks up; the values go through Django's gettext,
so the Japanese lives in one place (locale/ja/LC_MESSAGES/django.po) for templates and
scripts alike. `{name}` placeholders are filled in by the script.
"""

from __future__ import annotations

from django.utils.translation import gettext_lazy as _

MESSAGES = {
    # Buyo-fu terms
    "term.symbol": _("Buyo-fu symbol"),
    "term.primitive": _("motion primitive"),
    "term.boundary": _("boundary"),
    "part.HD": _("head"),
    "part.BD": _("torso"),
    "part.RAM": _("right arm"),
    "part.LAM": _("left arm"),
    "part.LG": _("legs"),
    "case.1": _("case 1: deceleration → constant speed"),
    "case.2": _("case 2: constant speed → acceleration"),
    "case.3": _("case 3: deceleration → acceleration"),
    "case.4": _("case 4: rotation extremum"),
    "case.5": _("case 5: speed minimum"),
    "case.6": _("case 6: rest onset"),
    "case.7": _("case 7: rest offset"),
    "case.0": _("manual"),
    # library
    "library.empty": _("No captures match these filters."),
    "library.count": _("Captures: {n}"),
    "library.page": _("page {page} of {pages}"),
    "library.untitled": _("(untitled)"),
    "library.noPerformer": _("performer unknown"),
    "library.noGenre": _("no genre"),
    "card.performer": _("Performer"),
    "card.genre": _("Genre"),
    "card.duration": _("Duration"),
    # upload
    "upload.chosen": _("Chosen: {name} ({size})"),
    "upload.noFile": _("Choose a motion file first."),
    "upload.sending": _("Uploading… {pct} %"),
    "upload.reading": _("Upload done; the server is reading the file…"),
    "upload.queued": _("Segmentation queued…"),
    "upload.running": _("Segmenting… {pct} %"),
    "upload.succeeded": _("Done."),
    "upload.failed": _("The run failed: {error}"),
    "upload.open": _("Open the capture"),
    # player
    "player.play": _("Play"),
    "player.pause": _("Pause"),
    "player.frame": _("frame {frame} / {last}"),
    "player.loading": _("Loading motion…"),
    "player.noWebgl": _("This browser cannot draw WebGL; the 3-D player is unavailable."),
    # capture
    "capture.notFound": _("This capture does not exist or is private: sign in to see your own."),
    "capture.signIn": _("Sign in"),
    "capture.loadError": _("Could not load the capture: {error}"),
    "lane.unavailable": _("not available: {reason}"),
    "lane.block": _("{part} primitive {index}: {start} – {end} s ({duration} s)"),
    "lane.tick": _("boundary at {time} s (frame {frame}); {cases}"),
    "lane.filled": _("in a short gap of missing samples that was filled in: less certain"),
    "legend.filled": _("hatched: in a filled gap"),
    # runs
    "status.queued": _("queued"),
    "status.running": _("running"),
    "status.succeeded": _("succeeded"),
    "status.failed": _("failed"),
    "status.canceled": _("canceled"),
    "runs.none": _("No runs yet."),
    "runs.manual": _("manual"),
    "runs.started": _("Run started."),
    "runs.progress": _("{status} {pct} %"),
    "runs.current": _("shown"),
    "runs.show": _("Show"),
    "runs.noCurves": _("This run has no feature curves (manual run or not finished)."),
    "runs.waiting": _("Waiting for the run to finish…"),
    "compare.pick": _("Choose two runs to compare."),
    "compare.summary": _(
        "{part}: {added} added, {removed} removed, {shifted} shifted, {same} same"
    ),
    "compare.added": _("added"),
    "compare.removed": _("removed"),
    "compare.shifted": _("shifted"),
    # edit
    "edit.saved": _("Saved as manual run {id}."),
    "edit.nothing": _("Nothing to save: start editing from a run."),
    "edit.help": _(
        "Drag a boundary tick to move it; double-click a lane to add one at that time; "
        "select a tick and press Delete to remove it."
    ),
    "edit.selected": _("Selected boundary: {part} frame {frame}"),
    # score
    "score.none": _("Save a manual run to score runs against it."),
    "score.unavailable": _("not scored: {reason}"),
    # marker mapping (C3D captures)
    "role.head": _("head"),
    "role.chest": _("chest"),
    "role.root": _("waist (root)"),
    "role.right_hand": _("right hand"),
    "role.left_hand": _("left hand"),
    "role.right_foot": _("right foot"),
    "role.left_foot": _("left foot"),
    "role.right_shoulder": _("right shoulder"),
    "role.right_elbow": _("right elbow"),
    "role.left_shoulder": _("left shoulder"),
    "role.left_elbow": _("left elbow"),
    "role.right_knee": _("right knee"),
    "role.left_knee": _("left knee"),
    "role.neck": _("neck"),
    "markers.add": _("add a marker…"),
    "markers.addTo": _("Add a marker to {role}"),
    "markers.remove": _("Take {label} away from {role}"),
    "markers.coverage": _("Parts with markers: {have}. Still without: {missing}."),
    "markers.coverageAll": _("All five parts have markers."),
    "markers.sourceInferred": _(
        "No shipped marker map fits: the map was inferred from the labels, as listed below."
    ),
    "markers.sourceMap": _("Read with the marker map {name} ({source})."),
    "markers.sourceNone": _("No marker label names a body part: map the markers here."),
    "markers.unused": _("unused"),
    "markers.defaultName": _("capture map"),
    "markers.madeInBrowser": _("mapped in the browser"),
    "markers.applying": _("Saving the map and starting a run…"),
    "markers.applied": _("Map saved; the run is going. The page reloads when it is done."),
    "markers.nameFirst": _("Give the map a name first."),
    "markers.savedNamed": _("Saved as the named map {name}."),
    # archives (export, import)
    "archives.noCaptures": _("No captures you may read yet."),
    "archives.pickFirst": _("Select at least one capture."),
    "archives.noFile": _("Choose an archive (.zip) or an ELAN file (.eaf) first."),
    "archives.eafNeedsCapture": _("An ELAN file imports as a manual run: choose its capture."),
    "archives.exportQueued": _("Export queued…"),
    "archives.exportRunning": _("Exporting… {pct} %"),
    "archives.exportDone": _(
        "Done: {size}, {captures} captures, {runs} runs, {primitives} primitives, {symbols} symbols."
    ),
    "archives.failed": _("Failed: {error}"),
    "archives.canceled": _("Canceled."),
    "archives.sending": _("Uploading… {pct} %"),
    "archives.importQueued": _("Import queued…"),
    "archives.importRunning": _("Importing… {pct} %"),
    "archives.nothingAdded": _("Done: nothing added, every record of the archive is here already."),
    "archives.added": _(
        "Done: added {captures} captures, {runs} runs, {primitives} primitives, {symbols} symbols."
    ),
    "archives.addedRun": _("Done: added the manual run {run}."),
    "archives.export": _("export"),
    "archives.import": _("import of {name}"),
    "archives.job": _("{kind}, {when}: {status}"),
    "archives.download": _("download"),
    "archives.none": _("None yet."),
    # notations (舞踊譜)
    "notation.laneOf": _("lane of the {part}"),
    "notation.unknown": _("unknown"),
    "notation.primitive": _("primitive"),
    "notation.itemSpan": _("frames {start} + {length} ({seconds} s)"),
    "notation.stretch": _("Drag to stretch"),
    "notation.refused": _("{code} cannot be placed: {why}"),
    "notation.wrongLane": _("{code} is a symbol of the {part}: drop it on that lane."),
    "notation.occupied": _("That place on the lane is taken."),
    "notation.unsaved": _("Unsaved changes"),
    "notation.saving": _("Saving…"),
    "notation.saved": _("Saved."),
    "notation.generating": _("Generating the motion…"),
    "notation.transcribing": _("Transcribing…"),
    "notation.generated": _("Generated: {frames} frames, {seconds} s."),
    "notation.nothingToPlay": _("Place a symbol on a lane to generate motion."),
    "notation.noRotations": _("no joint rotations (C3D)"),
    "notation.symbolCount": _("Symbols: {n}"),
    "notation.noSymbols": _("No symbols yet: confirm symbols on the symbol pages first."),
    "notation.notFound": _("This notation does not exist, or it is private."),
    "notation.loadError": _("The notation could not be loaded: {error}"),
    "notation.by": _("by {owner}"),
    "notation.draftOf": _("draft transcribed from a capture: {n} placed, {unknown} unknown"),
    "notation.readOnly": _("read only"),
    "notation.listTitle": _("Notations (舞踊譜)"),
    "notation.listEmpty": _("No notations yet."),
    "notation.newTitle": _("Untitled notation"),
    "notation.items": _("{n} items"),
    # generic
    "error.network": _("The server did not answer (network error)."),
    "error.status": _("The server answered {status}."),
}


def catalogue() -> dict[str, str]:
    """The catalogue in the active language."""
    return {key: str(value) for key, value in MESSAGES.items()}
