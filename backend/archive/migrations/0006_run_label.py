from django.db import migrations, models


class Migration(migrations.Migration):
    dependencies = [
        ("archive", "0005_capture_bytes_once_per_owner"),
    ]

    operations = [
        migrations.AddField(
            model_name="segmentationrun",
            name="label",
            field=models.CharField(blank=True, default="", max_length=120),
        ),
    ]
